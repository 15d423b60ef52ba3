// A simulated robot cell for RR-0994 ch. 2: a robot whose TRUE joint zeros differ from the nominal
// ones (unknown to the identification), optional construction defects, a camera on the wrist
// (wrist_from_cam) and a fixed scene of disks in front of it; an observation is what the camera
// measures: the image points of the disk centres through the ch. 3 camera model (RR-0994 (3.4)),
// with seeded pixel noise. Implements robot/joint_zeros.h's CameraRobot, so the procedures run on
// it exactly as they would on a real cell.
//
// Default cell (docs/robot.md): the aid-v5 preset (L1 500, L2 450, L3 400 mm), the report's camera
// (Fx 400, Fy 500, Xc 121, Yc 141, Kd 0, 256x256), wrist_from_cam = rotation of 1.98 deg and
// translation (0, -8, 189) mm (the report's ch. 4 result), a scene of 4 disks on two planes (two
// diagonal disks 60 mm nearer the camera: non-coplanar) 300 mm beyond the camera when the arm stands
// straight up, true zeros = nominal + (0.6, -1.2, 0.8, 1.5, -0.9, 0.7) deg.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/robot/identification.h"
#include "eyeinhand/robot/joint_zeros.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/target/rr0994_setups.h"
#include "eyeinhand/util/random.h"

namespace eyeinhand {

// Construction defects of the true arm (mm). "Not concurrent" in the report's sense (sec. 2.5):
struct RobotDefects {
  // Axis 4 displaced along the joint-2/3 axis direction: axes 1 and 4 never meet, so the extended
  // arm of (2.3) is not exactly singular (leaves a residual discrepancy for q0_2/q0_3).
  double axis4_offset = 0.0;
  // Axis 5 displaced from the line of axes 4 and 6 along their common normal (axes 4, 5, 6 not
  // concurrent; axes 4 and 6 stay coaxial at q5 = q0_5, so (2.2) stays exact).
  double axis5_offset = 0.0;
  // Link length errors added to L1, L2, L3 (aid-v5) / the translations of joints 2, 3, 4.
  double d_l1 = 0.0, d_l2 = 0.0, d_l3 = 0.0;
  bool Any() const { return axis4_offset != 0 || axis5_offset != 0 || d_l1 != 0 || d_l2 != 0 || d_l3 != 0; }
  // The defects used for "--defects report": a few tenths of a mm.
  static RobotDefects ReportLike();
};

// Applies the defects to a model (translations in the fixed transforms of joints 2-6, see above).
RobotModel ApplyDefects(const RobotModel& model, const RobotDefects& defects);

struct RobotCellOptions {
  RobotModel nominal = RobotModel::AidV5();
  JointVector true_offsets = DefaultTrueOffsets();  // true zero - nominal zero (radians)
  RobotDefects defects;
  Camera camera = Rr0994SimulationCamera();
  Rigid3 wrist_from_cam = JointZeroCellWristFromCam();
  // Scene points in the object frame and base_from_object; empty scene = the default 4 disks.
  std::vector<Eigen::Vector3d> scene_points;
  Rigid3 base_from_object;
  bool default_scene = true;  // build the default scene and base_from_object from the nominal arm
  double noise_sigma_px = 0.0;  // Gaussian noise on each image coordinate (px)
  Seed seed = 1;
  // When true, an observation fails as soon as a point leaves the image. Off by default: the coarse
  // scans of the procedures (+-5 deg) swing the 256x256 field of view by up to ~100 px, which a
  // real cell would avoid by a manual placement first; the simulated sensor is unbounded (a point
  // behind the camera still fails). RandomVisibleConfigurations always keeps the points inside.
  bool require_in_image = false;

  static JointVector DefaultTrueOffsets();
  bool IsValid(std::string* why = nullptr) const;
};

class SimulatedRobotCell : public CameraRobot {
 public:
  explicit SimulatedRobotCell(RobotCellOptions options);

  CameraObservation MoveAndObserve(const JointVector& q) override;
  // One more image at q without a move (new noise; moves() unchanged, images() counted).
  CameraObservation ObserveAgain(const JointVector& q) override;
  // Noise-free image points at q (no move counted); false if a point is behind the camera.
  bool ProjectAt(const JointVector& q, std::vector<Eigen::Vector2d>* pixels) const;
  // The true cam_from_object at q.
  Rigid3 CamFromObject(const JointVector& q) const;

  const RobotModel& true_robot() const { return true_robot_; }
  const RobotModel& nominal() const { return options_.nominal; }
  JointVector TrueZeros() const { return true_robot_.Zeros(); }
  const RobotCellOptions& options() const { return options_; }
  const std::vector<Eigen::Vector3d>& scene_points() const { return options_.scene_points; }
  const Rigid3& base_from_object() const { return options_.base_from_object; }
  int moves() const { return moves_; }
  int images() const { return images_; }

 private:
  CameraObservation Observe(const JointVector& q);

  RobotCellOptions options_;
  RobotModel true_robot_;
  std::mt19937 rng_;
  int moves_ = 0;
  int images_ = 0;
};

// A pose for the sec. 2.5 check seen by the default cell: the wrist a little off the base axis,
// tilted a few degrees, camera looking at the scene.
Rigid3 DefaultCheckPose(const RobotModel& nominal);

// N random configurations around the straight-up pose in which every scene point is seen (for the
// general identification), drawn with the cell's scene; deterministic in `seed`.
std::vector<JointVector> RandomVisibleConfigurations(const SimulatedRobotCell& cell, int n, Seed seed,
                                                     double spread_rad = 0.35);

// An identification problem observed by the cell: `n` configurations from
// RandomVisibleConfigurations (one image each, the cell's noise), the scene points as the target,
// the nominal robot, and initial wrist_from_cam / base_from_object = the true ones perturbed by
// `initial_error_deg` degrees and `initial_error_mm` mm (a hand-eye and a target placement known
// roughly, e.g. from RR-0994 ch. 4 and 5).
IdentificationProblem SimulateIdentificationProblem(SimulatedRobotCell& cell, int n, Seed seed,
                                                    double initial_error_deg = 1.0,
                                                    double initial_error_mm = 5.0);

}  // namespace eyeinhand
