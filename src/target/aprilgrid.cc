#include "eyeinhand/target/aprilgrid.h"

#include <cmath>

namespace eyeinhand {

// tag36h11 has 587 codes; Kalibr numbers the grid's tags 0 .. rows * cols - 1.
constexpr int kTag36h11Codes = 587;

bool AprilGridTarget::IsValid(std::string* why) const {
  std::string w;
  if (tag_rows < 1 || tag_cols < 1) w = "tagRows and tagCols must be >= 1";
  else if (tag_rows * tag_cols > kTag36h11Codes)
    w = "tagRows * tagCols = " + std::to_string(tag_rows * tag_cols) + " exceeds the 587 tag36h11 codes";
  else if (!std::isfinite(tag_size) || tag_size <= 0) w = "tagSize must be a positive number";
  else if (!std::isfinite(tag_spacing) || tag_spacing <= 0) w = "tagSpacing must be a positive number";
  if (why) *why = w;
  return w.empty();
}

int AprilGridTarget::CornerIndex(int id, int k) const {
  const int cols = 2 * tag_cols;
  const int base = 2 * (id / tag_cols) * cols + 2 * (id % tag_cols);
  const int offsets[4] = {0, 1, cols + 1, cols};
  return base + offsets[k];
}

Eigen::Vector3d AprilGridTarget::Corner(int index) const {
  const int cols = 2 * tag_cols;
  const int r = index / cols, c = index % cols;
  return {(c / 2) * (1 + tag_spacing) * tag_size + (c % 2) * tag_size,
          (r / 2) * (1 + tag_spacing) * tag_size + (r % 2) * tag_size, 0.0};
}

std::vector<Eigen::Vector3d> AprilGridTarget::Corners() const {
  std::vector<Eigen::Vector3d> out(NumCorners());
  for (int i = 0; i < NumCorners(); ++i) out[i] = Corner(i);
  return out;
}

Eigen::Vector2d AprilGridTarget::TagOrigin(int id) const {
  return Corner(CornerIndex(id, 0)).head<2>();
}

}  // namespace eyeinhand
