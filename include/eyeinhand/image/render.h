// Synthetic images of the disk target (target/disk_grid.h) through the full camera model.
//
// Each disk's projected boundary (image/disk_projection.h: every vertex through Camera::Project,
// distortion included, chord error <= 1e-4 px) is rasterised with EXACT area coverage: a pixel's
// coverage is the area of its unit square inside the polygon (signed-area accumulation along the
// edges, then a prefix sum along each row; the polygon is first clipped to the image). The grey
// level is
//
//   I(x, y) = gain(x, y) * (background - (background - disk) * coverage(x, y))   (* then blur, noise)
//
// with gain(x, y) = 1 + g_x (x - w/2) / w + g_y (y - h/2) / h (an illumination gradient), an
// optional Gaussian blur (sigma in px, separable, mirrored borders), white Gaussian sensor noise
// (sigma in grey levels, seeded) and rounding to the output's bit depth. Without blur, noise and
// gradient, the intensity-weighted centroid of a disk's pixels equals the area centroid of its
// projected region to the rounding of the grey levels (tested: < 0.002 px at 8 bits).
//
// Pixel convention: pixel (0, 0) is the centre of the top-left pixel; pixel i covers [i-0.5, i+0.5].
// Ground truth per disk: the projection of its centre (what calibration needs) and the area
// centroid (what an unbiased centre-of-gravity detector measures).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/target/chessboard.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/util/status.h"
#include "eyeinhand/util/random.h"

namespace eyeinhand {

struct RenderOptions {
  // Image size; 0 = the camera's size (the report: 256 x 256).
  int width = 0;
  int height = 0;
  int bit_depth = 8;  // 8 or 16
  // Grey levels as fractions of white (max_value): dark disks on a bright background by default;
  // swap them for bright disks.
  double background = 0.8;
  double disk = 0.15;
  // Relative illumination gain change across the image in x and y (0 = uniform).
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  double blur_sigma_px = 0.0;  // Gaussian blur (0 = none)
  double noise_sigma = 0.0;    // sensor noise, standard deviation in grey levels of the output
  Seed seed = 1;
  double max_chord_error_px = 1e-4;

  bool IsValid(std::string* why = nullptr) const;
};

struct RenderedDisk {
  int stage = 0, row = 0, col = 0;
  Eigen::Vector3d object = Eigen::Vector3d::Zero();       // centre in the object frame
  bool in_front = false;                                  // the whole disk is in front of the camera
  bool inside = false;                                    // fully inside the image (1 px margin)
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();    // Project(cam_from_object * centre)
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // area centroid of the projected disk
  double area_px = 0.0;
};

struct RenderResult : ResultStatus {
  GrayImage image;
  std::vector<RenderedDisk> disks;  // row-major, rows * cols entries
};

// One image of the target at stage position `stage` (index into target.stage_z).
RenderResult RenderTarget(const Camera& camera, const Rigid3& cam_from_object,
                          const DiskGridTarget& target, int stage, const RenderOptions& options = {});

// The report's image set: one image per stage position (stage_z.size() images), same camera and
// pose; image k uses noise seed options.seed + k.
std::vector<RenderResult> RenderStageImages(const Camera& camera, const Rigid3& cam_from_object,
                                            const DiskGridTarget& target,
                                            const RenderOptions& options = {});

// Planar scenes of straight-edged polygons (chessboards, tag grids) rendered the same way: every
// polygon lies in the object plane z_o = 0 and has its own grey level (fraction of white); the rest
// of the plane has options.background. Under lens distortion a straight edge images to a curve:
// each edge is subdivided (recursive bisection in the object plane) until the projected midpoint
// of every piece is within options.max_chord_error_px of its chord, then the polygon through the
// projected vertices is rasterised with exact area coverage. Polygons must not overlap (shared
// edges are fine: their coverages add to 1). The grey level is
//   I = gain * (background + sum_k (level_k - background) * coverage_k)   (* then blur, noise).
struct PlanarPolygon {
  std::vector<Eigen::Vector2d> vertices;  // (x_o, y_o), either orientation
  double level = 0.0;
};

struct PlanarRenderResult : ResultStatus {
  GrayImage image;
};

// Fails (kInvalidInput) when a polygon point is not in front of the camera.
PlanarRenderResult RenderPlanarPolygons(const Camera& camera, const Rigid3& cam_from_object,
                                        const std::vector<PlanarPolygon>& polygons,
                                        const RenderOptions& options = {});

struct RenderedCorner {
  int row = 0, col = 0;
  Eigen::Vector3d object = Eigen::Vector3d::Zero();
  bool in_front = false;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();  // Project(cam_from_object * object)
  // Inside the image with `margin` px to spare (ChessboardRenderResult::inside_margin_px).
  bool inside = false;
};

struct ChessboardRenderResult : ResultStatus {
  GrayImage image;
  std::vector<RenderedCorner> corners;  // row-major, rows * cols
  double inside_margin_px = 2.0;
};

// A chessboard (target/chessboard.h): black squares at options.disk, white squares and the
// paper around the board at options.background. Truth: every inner corner projected.
ChessboardRenderResult RenderChessboard(const Camera& camera, const Rigid3& cam_from_object,
                                        const ChessboardTarget& target, const RenderOptions& options = {});

// The squares of a chessboard as planar polygons (black ones at level `black`).
std::vector<PlanarPolygon> ChessboardPolygons(const ChessboardTarget& target, double black);

// Adds the exact area coverage of a polygon (pixel coordinates, any orientation, may extend beyond
// the image) to `coverage` (width * height, row-major). Exposed for tests.
void AccumulatePolygonCoverage(const std::vector<Eigen::Vector2d>& polygon, int width, int height,
                               std::vector<double>* coverage);

}  // namespace eyeinhand
