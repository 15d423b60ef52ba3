#include "eyeinhand/image/render_aprilgrid.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cstdlib>
#include <memory>

namespace eyeinhand {

std::vector<PlanarPolygon> AprilGridPolygons(const AprilGridTarget& target, double black) {
  std::vector<PlanarPolygon> out;
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family(tag36h11_create(), tag36h11_destroy);
  const int border = (family->total_width - family->width_at_border) / 2;  // white cells outside the black square
  const double cell = target.tag_size / family->width_at_border;
  for (int id = 0; id < target.NumTags(); ++id) {
    // The shared library exports apriltag_to_image but not image_u8_destroy: free its two blocks.
    std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> tag(apriltag_to_image(family.get(), id), [](image_u8_t* im) {
      std::free(im->buf);
      std::free(im);
    });
    const Eigen::Vector2d o = target.TagOrigin(id);
    for (int j = 0; j < tag->height; ++j) {
      // Cell row j (row 0 at the top of the printed tag) spans y_o from the black square's bottom edge up.
      const double y0 = o.y() + (family->width_at_border - 1 - (j - border)) * cell, y1 = y0 + cell;
      for (int i = 0; i < tag->width;) {
        if (tag->buf[j * tag->stride + i] != 0) {
          ++i;
          continue;
        }
        int e = i;
        while (e < tag->width && tag->buf[j * tag->stride + e] == 0) ++e;
        const double x0 = o.x() + (i - border) * cell, x1 = o.x() + (e - border) * cell;
        out.push_back({{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, black});
        i = e;
      }
    }
  }
  return out;
}

AprilGridRenderResult RenderAprilGrid(const Camera& camera, const Rigid3& cam_from_object,
                                      const AprilGridTarget& target, const RenderOptions& options) {
  AprilGridRenderResult r;
  std::string why;
  if (!target.IsValid(&why)) {
    r.message = "AprilGrid target: " + why;
    return r;
  }
  PlanarRenderResult p = RenderPlanarPolygons(camera, cam_from_object, AprilGridPolygons(target, options.disk), options);
  if (!p.IsUsable()) {
    r.message = p.message;
    return r;
  }
  r.image = std::move(p.image);
  for (int i = 0; i < target.NumCorners(); ++i) {
    Eigen::Vector2d px(-1, -1);
    const bool ok = camera.Project(cam_from_object * target.Corner(i), &px);
    r.corner_px.push_back(px);
    r.corner_inside.push_back(ok && px.x() >= 2 && px.y() >= 2 && px.x() <= r.image.width - 3 &&
                              px.y() <= r.image.height - 3);
  }
  r.status = Status::kOk;
  return r;
}

}  // namespace eyeinhand
