// Kalibr's AprilGrid (aslam_cameras_april GridCalibrationTargetAprilgrid; docs/formats.md): tag_rows x
// tag_cols tag36h11 tags, ids row-major from 0 starting at the bottom-left tag, each a black square of
// side tag_size (edge to edge of the black border) with tag_spacing * tag_size of white between
// neighbouring tags.
//
// Corners: the grid of 2 tag_rows x 2 tag_cols tag corners, numbered row-major from the bottom-left
// (index = r * 2 tag_cols + c), so tag t (row t / tag_cols, column t % tag_cols) owns corners
// b, b + 1, b + 2 tag_cols + 1, b + 2 tag_cols with b = 2 (t / tag_cols) * 2 tag_cols + 2 (t % tag_cols):
// its bottom-left, bottom-right, top-right and top-left corners, the order in which the apriltag
// library returns them. Corner (r, c) lies at
//   x_o = (c / 2) (1 + tag_spacing) tag_size + (c % 2) tag_size,
//   y_o = (r / 2) (1 + tag_spacing) tag_size + (r % 2) tag_size,   z_o = 0,
// with integer division: x_o along the tag columns, y_o up the printed tags (from a tag's bottom
// edge to its top edge), z_o = x_o x y_o out of the board towards the viewer. Units are tag_size's.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace eyeinhand {

struct AprilGridTarget {
  int tag_rows = 6;
  int tag_cols = 6;
  double tag_size = 0.088;   // side of a tag's black square
  double tag_spacing = 0.3;  // white gap between tags / tag_size

  bool IsValid(std::string* why = nullptr) const;
  int NumTags() const { return tag_rows * tag_cols; }
  int NumCorners() const { return 4 * NumTags(); }
  // Index of corner k (0 bottom-left, 1 bottom-right, 2 top-right, 3 top-left) of tag `id`.
  int CornerIndex(int id, int k) const;
  // Object coordinates of corner `index`.
  Eigen::Vector3d Corner(int index) const;
  std::vector<Eigen::Vector3d> Corners() const;
  // Bottom-left corner of tag `id`'s black square.
  Eigen::Vector2d TagOrigin(int id) const;
};

}  // namespace eyeinhand
