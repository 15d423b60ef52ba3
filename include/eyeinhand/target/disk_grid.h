// The calibration target of RR-0994 (fig. 3.4): a rectangular grid of disks on a plane, optionally
// translated along its normal z_o to several stage positions (the report: 6 x 8 disks, 5 positions
// equidistant over 20 cm, 240 points). Object frame: the grid lies in z_o = stage offset, disk (r, c)
// centred at origin + (c * pitch, r * pitch, 0). Units are the user's (mm by default).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace eyeinhand {

struct DiskGridTarget {
  int rows = 6;                                      // disks along y_o
  int cols = 8;                                      // disks along x_o
  double pitch = 32.0;                               // centre-to-centre distance
  double radius = 8.0;                               // disk radius (for rendering/detection)
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // centre of disk (0, 0) in (x_o, y_o)
  std::vector<double> stage_z = {0.0};               // z_o of each stage position

  int DisksPerPlane() const { return rows * cols; }
  // Centre of disk (row, col) at stage position `stage`.
  Eigen::Vector3d Centre(int stage, int row, int col) const {
    return {origin.x() + col * pitch, origin.y() + row * pitch, stage_z[stage]};
  }
  // All centres, stage-major then row-major: index = (stage * rows + row) * cols + col.
  std::vector<Eigen::Vector3d> Centres() const;
  // Centres of one stage position.
  std::vector<Eigen::Vector3d> PlaneCentres(int stage) const;
};

}  // namespace eyeinhand
