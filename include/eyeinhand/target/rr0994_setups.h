// The setups of RR-0994's experiments, in one place: the simulated camera, the targets and the
// transforms each experiment uses. The report prints the camera of its ch. 3 simulation, the
// measured wrist_from_cam (§4.2) and the validation poses (§5.1), but not the grid's pitch or
// placement; each experiment below states the choice it makes (docs/simulation.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/disk_grid.h"

namespace eyeinhand {

// The true camera of the ch. 3 simulation (§3.2): 256 x 256, Fx 400, Fy 500, Xc 121, Yc 141, Kd 0
// (rr0994 model). Every simulated experiment uses it: the calibration study, the joint-zero cell,
// the hand-eye scenes, the demo.
Camera Rr0994SimulationCamera();

// ---- ch. 3, the calibration study (Tables 3.1-3.3; sim/rr0994_study.h, the demo's ch. 3 stage) ----
// The true pose: translation (-100, -120, 500) mm, rotation vector (14.912, 16.920, 31.362) deg.
Rigid3 CalibrationStudyCamFromObject();
// 6 x 8 disks, pitch 30 mm, radius 5 mm, disk (0, 0) at (10, -20) mm, stages z_o = 0, 50, ..., 200
// mm: among the 6 x 8 grids whose 240 centres stay >= 6 px inside the image, the one whose
// Cramer-Rao sd are closest to Table 3.2's (docs/simulation.md).
DiskGridTarget CalibrationStudyTarget();

// ---- the default disk target of `eyeinhand render` / `detect` (no --target) and the image tests ----
// 6 x 8 disks, pitch 32 mm, radius 8 mm, origin (0, 0), stages z_o = 0, 50, ..., 200 mm (the report's
// fig. 3.4 layout with a pitch near the origin that matches Table 3.2's sd under +-eps/2 noise).
DiskGridTarget DefaultDiskGridTarget();

// ---- ch. 4-5, the hand-eye experiment (sim/handeye_sim.h; the demo's hand-eye stage) ----
// wrist_from_cam as measured in §4.2 (M_p^c: rotation of 1.98 deg, T = (0, -8, 189) mm).
Rigid3 HandEyeStudyWristFromCam();
// base_from_object of the first validation pose of §5.1 ([I | (0, 0, 1000)] * M_c^o(1)).
Rigid3 HandEyeStudyBaseFromObject();
// base_from_cam of the three validation poses printed in §5.1 (M_r^c(1..3)).
std::vector<Rigid3> HandEyeStudyValidationBaseFromCam();
// The hand-eye scenes' target points: a 6 x 8 grid of centres, pitch 20 mm (x_o = 20 i, i < 6;
// y_o = 20 j, j < 8), at 5 positions z_o = 0, -50, ..., -200 mm (towards the camera), 240 points,
// origin at a corner; ordered by position, then i, then j.
std::vector<Eigen::Vector3d> HandEyeStudyTargetPoints();

// ---- ch. 2, the joint-zero cell (sim/robot_cell.h) ----
// §4.2's figures without its axis: a rotation of 1.98 deg about (1, 1, 0) / sqrt(2) and
// T = (0, -8, 189) mm.
Rigid3 JointZeroCellWristFromCam();

}  // namespace eyeinhand
