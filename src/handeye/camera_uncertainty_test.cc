#include "eyeinhand/handeye/camera_uncertainty.h"

#include <gtest/gtest.h>

#include <random>

#include "handeye_test_util.h"

namespace eyeinhand {
namespace {

using handeye_test::MakeViewingScene;

// A camera error that moves the camera frame rigidly: cam_from_object(i) -> D(params) cam_from_object(i)
// with D = (exp(w (cx - cx0)), b (fx - fx0)). The chain then holds exactly with X' = X D^-1, so
// d(left perturbation of R_X)/d cx = -R_X w, d(t_X)/d fx = -R_X b, every other column 0, and central
// differences of this linear dependence are exact up to the solver's rounding.
TEST(PropagateCameraUncertainty, RigidCameraFrameErrorGivesTheExactJacobian) {
  std::mt19937 rng(3);
  const handeye_test::Scene s = MakeViewingScene(rng, 8, 35.0, false);
  const Camera camera = s.camera;
  const Eigen::Vector3d w(0.3e-3, -0.2e-3, 0.5e-3);  // rad per px of cx
  const Eigen::Vector3d b(0.4, -0.1, 0.8);           // mm per px of fx
  HandEyePoseEstimator estimator = [&](const Camera& cam, std::vector<HandEyePose>* poses) {
    const double dfx = cam.params()[0] - camera.params()[0], dcx = cam.params()[2] - camera.params()[2];
    const Rigid3 d(RotationFromVector(w * dcx), b * dfx);
    for (size_t i = 0; i < poses->size(); ++i) (*poses)[i].cam_from_object = d * *s.poses[i].cam_from_object;
    return true;
  };
  const int np = camera.NumParams();
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(np, np);
  cov(0, 0) = 4.0;   // sd fx 2 px
  cov(2, 2) = 1.0;   // sd cx 1 px
  cov(0, 2) = cov(2, 0) = 0.5;
  cov(1, 1) = 9.0;   // fy: moves nothing
  HandEyeOptions options;
  options.method = HandEyeMethod::kTsai;
  const CameraUncertaintyResult r = PropagateCameraUncertainty(s.poses, camera, cov, estimator, options);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(6, np);
  j.block<3, 1>(3, 0) = -s.wrist_from_cam.rotation * b;
  j.block<3, 1>(0, 2) = -s.wrist_from_cam.rotation * w;
  EXPECT_LE((r.jacobian - j).cwiseAbs().maxCoeff(), 1e-8) << r.jacobian;
  const Matrix6d expected = j * cov * j.transpose();
  EXPECT_LE((r.covariance - expected).cwiseAbs().maxCoeff(), 1e-8 * expected.cwiseAbs().maxCoeff());
}

TEST(PropagateCameraUncertainty, BadInputs) {
  std::mt19937 rng(4);
  const handeye_test::Scene s = MakeViewingScene(rng, 6, 35.0, false);
  const int np = s.camera.NumParams();
  HandEyePoseEstimator keep = [](const Camera&, std::vector<HandEyePose>*) { return true; };
  HandEyePoseEstimator fail = [](const Camera&, std::vector<HandEyePose>*) { return false; };
  const CameraUncertaintyResult wrong_size =
      PropagateCameraUncertainty(s.poses, s.camera, Eigen::MatrixXd::Identity(np + 1, np + 1), keep);
  EXPECT_EQ(wrong_size.status, Status::kInvalidInput);
  EXPECT_NE(wrong_size.message.find("expected " + std::to_string(np)), std::string::npos) << wrong_size.message;
  const CameraUncertaintyResult no_estimator =
      PropagateCameraUncertainty(s.poses, s.camera, Eigen::MatrixXd::Identity(np, np), nullptr);
  EXPECT_EQ(no_estimator.status, Status::kInvalidInput);
  const CameraUncertaintyResult failing =
      PropagateCameraUncertainty(s.poses, s.camera, Eigen::MatrixXd::Identity(np, np), fail);
  EXPECT_EQ(failing.status, Status::kNoConvergence);
  // A camera whose estimate does not move the poses carries no hand-eye uncertainty.
  const CameraUncertaintyResult none =
      PropagateCameraUncertainty(s.poses, s.camera, Eigen::MatrixXd::Identity(np, np), keep);
  ASSERT_TRUE(none.IsUsable()) << none.message;
  EXPECT_LE(none.covariance.cwiseAbs().maxCoeff(), 1e-20);
}

}  // namespace
}  // namespace eyeinhand
