// OpenCV's asymmetric circle grid (cv::findCirclesGrid with CALIB_CB_ASYMMETRIC_GRID; the object
// points of OpenCV's calibration sample, calcBoardCornerPositions): `rows` rows of `cols` disks, the
// odd rows shifted by half a period. Disk (i, j), row i in 0..rows-1, j in 0..cols-1, index
// i * cols + j (the order findCirclesGrid returns), is centred at
//   ((2 j + i mod 2) spacing, i spacing, 0),
// so disks of one row are 2 spacing apart and each disk's nearest neighbours are the diagonal ones at
// sqrt(2) spacing. OpenCV's boardSize is (cols, rows), e.g. (4, 11) for its sample pattern. Object
// frame as OpenCV's: x_o along a row, y_o from row to row, z_o = x_o x y_o into the board (seen from
// the front, x_o points right and y_o down in the image for an upright board).
#pragma once

#include <Eigen/Core>
#include <string>

namespace eyeinhand {

struct AsymmetricCircleGridTarget {
  int rows = 11;
  int cols = 4;
  double spacing = 20.0;  // half the distance between neighbouring disks of one row
  double radius = 5.0;    // disk radius (< spacing / sqrt 2)

  bool IsValid(std::string* why = nullptr) const;
  int NumDisks() const { return rows * cols; }
  Eigen::Vector3d Centre(int index) const {
    const int i = index / cols, j = index % cols;
    return {(2 * j + i % 2) * spacing, i * spacing, 0.0};
  }
};

}  // namespace eyeinhand
