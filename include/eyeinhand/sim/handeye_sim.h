// Simulated hand-eye scenes: the report's experiment (RR-0994 §4.2 wrist-rotation protocol and the
// three validation poses of §5.1) and general motion sets for tests and benchmarks.
//
// Truth by default: wrist_from_cam = the report's result, R_p^c the rotation printed in §4.2
// (projected onto SO(3): 1.98 degrees) and T_p^c = (0, -8, 189) mm.
// Noise model (as HandEyeOptions): robot rotation a left perturbation in the base frame, camera pose
// rotation a left perturbation in the camera frame, translations additive; image points Gaussian
// (pixel_sd) or, with uniform_pixel_noise, uniform in [-pixel_sd, +pixel_sd] as in RR-0994 ch. 3.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/target/rr0994_setups.h"
#include "eyeinhand/util/random.h"

namespace eyeinhand {

// The report's camera, wrist_from_cam, base_from_object and target points: target/rr0994_setups.h
// (HandEyeStudy*; kReportValidation shifts the target points by (110, 100, 0) mm to keep them in
// the image of the printed poses).

enum class HandEyeProtocol {
  kGeneral,          // each pose rotated from the previous by [min, max] degrees about a random axis
  kWristRotations,   // RR-0994 §4.2: wrist position fixed, rotations about x, y, z of the wrist
  kReportValidation  // RR-0994 §5.1: the three printed camera poses M_r^c(1..3)
};

struct HandEyeSimOptions {
  HandEyeProtocol protocol = HandEyeProtocol::kGeneral;
  int num_poses = 10;               // kGeneral, kWristRotations
  double min_rotation_deg = 10.0;   // kGeneral: consecutive relative rotations
  double max_rotation_deg = 40.0;   // kGeneral; kWristRotations: amplitude of the wrist rotations
  double robot_rotation_sd_deg = 0.0, robot_translation_sd = 0.0;
  double camera_rotation_sd_deg = 0.0, camera_translation_sd = 0.0;  // on cam_from_object
  bool with_points = false;  // image points of HandEyeStudyTargetPoints through the camera
  double pixel_sd = 0.0;
  bool uniform_pixel_noise = false;
  Rigid3 wrist_from_cam = HandEyeStudyWristFromCam();
  Seed seed = 1;
};

struct HandEyeSimScene {
  Rigid3 wrist_from_cam, base_from_object;  // truth
  Camera camera;
  std::vector<HandEyePose> poses;           // noisy measurements
  std::vector<Rigid3> true_cam_from_object;
};

HandEyeSimScene SimulateHandEye(const HandEyeSimOptions& options);

// Robot pose noise that comes from the joints: a serial arm (any number of joints) at joint readings
// q_i = q_nominal + u_i (u_i uniform in [-spread, spread] per joint); the measured
// base_from_wrist is FK(q_i + dq_i), dq_i ~ N(0, joint_sd^2 I): the pose error is the Jacobian image
// of the joint noise (anisotropic, correlated between rotation and translation, pose dependent),
// not the isotropic flange-frame noise of HandEyeNoise. The target sits `target_distance` in front
// of the camera at q_nominal; cam_from_object follows from the true chain, with camera noise as
// HandEyeSimOptions (rotation about the target origin, or about the camera centre).
struct HandEyeJointNoiseOptions {
  int num_poses = 10;
  Eigen::VectorXd q_nominal;        // size num_joints (empty: the robot's zeros)
  double joint_spread_deg = 20.0;
  double joint_sd_deg = 0.02;
  double camera_rotation_sd_deg = 0.05, camera_translation_sd = 0.2;
  bool camera_noise_about_centre = false;
  double target_distance = 600.0;
  Rigid3 wrist_from_cam;
};
// The joint readings, true and measured robot poses are returned through the scene (poses hold the
// measured ones). `rng` advances.
HandEyeSimScene SimulateHandEyeJointNoise(const RobotModel& robot, const HandEyeJointNoiseOptions& options,
                                          std::mt19937& rng);

}  // namespace eyeinhand
