// Synthetic images of a Kalibr AprilGrid (target/aprilgrid.h) through the full camera model,
// with the planar polygon renderer (image/render.h: exact area coverage, edges curved by the
// distortion, blur, noise). Each tag is drawn from the apriltag library's own tag36h11 bit pattern
// (apriltag_to_image): its black code cells, grouped in horizontal runs, become polygons at level
// options.disk on the white (options.background) board.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/target/aprilgrid.h"

namespace eyeinhand {

struct AprilGridRenderResult : ResultStatus {
  GrayImage image;
  // Truth per grid corner (index order): Project(cam_from_object * corner), and whether it lies
  // inside the image with 2 px to spare.
  std::vector<Eigen::Vector2d> corner_px;
  std::vector<bool> corner_inside;
};

// The tags' black cells as planar polygons (tag `id`'s code, Kalibr's placement).
std::vector<PlanarPolygon> AprilGridPolygons(const AprilGridTarget& target, double black);

AprilGridRenderResult RenderAprilGrid(const Camera& camera, const Rigid3& cam_from_object,
                                      const AprilGridTarget& target, const RenderOptions& options = {});

}  // namespace eyeinhand
