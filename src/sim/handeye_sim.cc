#include "eyeinhand/sim/handeye_sim.h"

#include <random>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

namespace {

Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

Rigid3 Perturb(const Rigid3& t, double rot_sd_rad, double trans_sd, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(n(rng), n(rng), n(rng)), d(n(rng), n(rng), n(rng));
  return Rigid3(RotationFromVector(rot_sd_rad * w) * t.rotation, t.translation + trans_sd * d);
}

}  // namespace

HandEyeSimScene SimulateHandEye(const HandEyeSimOptions& o) {
  EYEINHAND_CHECK(o.num_poses >= 1, "num_poses must be >= 1");
  std::mt19937 rng(o.seed);
  HandEyeSimScene s;
  s.wrist_from_cam = o.wrist_from_cam;
  s.camera = Rr0994SimulationCamera();
  const Rigid3& x = s.wrist_from_cam;
  std::vector<Rigid3> wrists;
  switch (o.protocol) {
    case HandEyeProtocol::kReportValidation: {
      s.base_from_object = HandEyeStudyBaseFromObject();
      for (const Rigid3& c : HandEyeStudyValidationBaseFromCam()) wrists.push_back(c * x.Inverse());
      break;
    }
    case HandEyeProtocol::kWristRotations: {
      // The target centred in the first view, 600 mm ahead; the wrist then only rotates about its
      // own origin (T_r(ij)^p = 0), alternately about its x, y and z axes.
      const Rigid3 cam0(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-50.0, -70.0, 600.0));
      s.base_from_object = Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1000)) * x * cam0;
      const Rigid3 wrist0 = s.base_from_object * cam0.Inverse() * x.Inverse();
      std::uniform_real_distribution<double> amp(0.5, 1.0);
      for (int k = 0; k < o.num_poses; ++k) {
        if (k == 0) {
          wrists.push_back(wrist0);
          continue;
        }
        const int axis = (k - 1) % 3;
        const double sign = ((k - 1) / 3) % 2 == 0 ? 1.0 : -1.0;
        const double deg = (axis == 2 ? 3.0 : 1.0) * o.max_rotation_deg * amp(rng) * sign;
        wrists.push_back(wrist0 * Rigid3(RotationFromAxisAngle(Eigen::Vector3d::Unit(axis), RadFromDeg(deg)),
                                         Eigen::Vector3d::Zero()));
      }
      break;
    }
    case HandEyeProtocol::kGeneral: {
      s.base_from_object = Rigid3(RotationFromVector(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(800, 100, 0));
      std::uniform_real_distribution<double> ang(o.min_rotation_deg, o.max_rotation_deg), pos(-200.0, 200.0);
      Eigen::Matrix3d r = RotationFromVector(RandomUnitVector(rng) * 1.0);
      for (int k = 0; k < o.num_poses; ++k) {
        if (k > 0) r = r * RotationFromVector(RandomUnitVector(rng) * RadFromDeg(ang(rng)));
        wrists.push_back(Rigid3(r, Eigen::Vector3d(400 + pos(rng), pos(rng), 500 + pos(rng))));
      }
      break;
    }
  }
  // In the §5.1 poses the object origin is at (-156, -166) mm off the optical axis (M_c^o(1)):
  // the grid is shifted there so that it stays in the 256 x 256 image.
  std::vector<Eigen::Vector3d> target = HandEyeStudyTargetPoints();
  if (o.protocol == HandEyeProtocol::kReportValidation)
    for (Eigen::Vector3d& t : target) t += Eigen::Vector3d(110.0, 100.0, 0.0);
  for (size_t k = 0; k < wrists.size(); ++k) {
    const Rigid3 cam_from_object = (wrists[k] * x).Inverse() * s.base_from_object;
    s.true_cam_from_object.push_back(cam_from_object);
    HandEyePose p;
    p.name = "pose" + std::to_string(k + 1);
    p.base_from_wrist = Perturb(wrists[k], RadFromDeg(o.robot_rotation_sd_deg), o.robot_translation_sd, rng);
    if (o.with_points) {
      std::normal_distribution<double> gauss(0.0, o.pixel_sd);
      std::uniform_real_distribution<double> uni(-o.pixel_sd, o.pixel_sd);
      for (const Eigen::Vector3d& xo : target) {
        Eigen::Vector2d px;
        if (!s.camera.Project(cam_from_object * xo, &px)) continue;
        if (px.x() < 0 || px.y() < 0 || px.x() > s.camera.width() - 1 || px.y() > s.camera.height() - 1) continue;
        if (o.pixel_sd > 0.0)
          px += o.uniform_pixel_noise ? Eigen::Vector2d(uni(rng), uni(rng)) : Eigen::Vector2d(gauss(rng), gauss(rng));
        p.points.push_back({xo, px});
      }
      const PoseResult pr = EstimatePose(s.camera, p.points);
      if (pr.IsUsable()) p.cam_from_object = pr.cam_from_object;
    } else {
      p.cam_from_object = Perturb(cam_from_object, RadFromDeg(o.camera_rotation_sd_deg), o.camera_translation_sd, rng);
    }
    s.poses.push_back(p);
  }
  return s;
}

HandEyeSimScene SimulateHandEyeJointNoise(const RobotModel& robot, const HandEyeJointNoiseOptions& o,
                                          std::mt19937& rng) {
  const int nj = robot.num_joints();
  const Eigen::VectorXd q0 = o.q_nominal.size() == 0 ? robot.Zeros() : o.q_nominal;
  EYEINHAND_CHECK(q0.size() == nj, "q_nominal must have one value per joint");
  HandEyeSimScene s;
  s.wrist_from_cam = o.wrist_from_cam;
  s.base_from_object =
      robot.BaseFromWrist(q0) * o.wrist_from_cam * Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, o.target_distance));
  std::uniform_real_distribution<double> u(-RadFromDeg(o.joint_spread_deg), RadFromDeg(o.joint_spread_deg));
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < o.num_poses; ++i) {
    Eigen::VectorXd q = q0, dq(nj);
    for (int j = 0; j < nj; ++j) {
      q(j) += u(rng);
      dq(j) = RadFromDeg(o.joint_sd_deg) * g(rng);
    }
    HandEyePose p;
    p.name = "j" + std::to_string(i);
    const Rigid3 cam_from_object = (robot.BaseFromWrist(q) * o.wrist_from_cam).Inverse() * s.base_from_object;
    s.true_cam_from_object.push_back(cam_from_object);
    p.base_from_wrist = robot.BaseFromWrist(q + dq);
    const Eigen::Vector3d w(g(rng), g(rng), g(rng)), d(g(rng), g(rng), g(rng));
    const Eigen::Matrix3d e = RotationFromVector(RadFromDeg(o.camera_rotation_sd_deg) * w);
    const Eigen::Vector3d t = o.camera_noise_about_centre ? Eigen::Vector3d(e * cam_from_object.translation)
                                                          : cam_from_object.translation;
    p.cam_from_object = Rigid3(e * cam_from_object.rotation, t + o.camera_translation_sd * d);
    s.poses.push_back(p);
  }
  return s;
}

}  // namespace eyeinhand
