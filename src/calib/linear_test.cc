#include "eyeinhand/calib/linear.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/geometry/rotation.h"
#include "linear_test_scenes.h"

namespace eyeinhand {
namespace {

using testing::RelativeError;
using testing::Scene;

constexpr double kExact = 1e-9;  // relative error of a noise-free recovery

void ExpectCameraNear(const Camera& estimate, const Camera& truth, double tol) {
  EXPECT_LE(RelativeError(estimate.fx(), truth.fx()), tol) << estimate.fx() << " vs " << truth.fx();
  EXPECT_LE(RelativeError(estimate.fy(), truth.fy()), tol) << estimate.fy() << " vs " << truth.fy();
  EXPECT_LE(RelativeError(estimate.cx(), truth.cx()), tol) << estimate.cx() << " vs " << truth.cx();
  EXPECT_LE(RelativeError(estimate.cy(), truth.cy()), tol) << estimate.cy() << " vs " << truth.cy();
}

void ExpectPoseNear(const Rigid3& estimate, const Rigid3& truth, double tol) {
  EXPECT_LE(RotationDistance(estimate, truth), tol);
  EXPECT_LE(TranslationDistance(estimate, truth) / truth.translation.norm(), tol)
      << estimate.translation.transpose() << " vs " << truth.translation.transpose();
  EXPECT_TRUE(IsRigid(estimate.rotation, 1e-12));
}

TEST(CalibrateLinear, ReportSetupRecoveredExactly) {
  const Scene scene = testing::ReportScene();
  ASSERT_EQ(scene.points.size(), 240u);
  const LinearCalibrationResult r = CalibrateLinear(scene.points, 256, 256);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  ExpectCameraNear(r.camera, scene.camera, kExact);
  EXPECT_EQ(r.camera.Param("kd"), 0.0);
  EXPECT_EQ(r.camera.width(), 256);
  EXPECT_EQ(r.camera.height(), 256);
  ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
  // C (3.11) weighs pixel errors by the depth (rows are z (Xp - Xd)): 1e-8 px at z ~ 500.
  EXPECT_LE(std::abs(r.lambda), 480 * std::pow(700.0 * 1e-8, 2));
  EXPECT_LE(r.rms_px, 1e-8);
}

TEST(CalibrateLinear, ExactOnRandomCamerasTargetsAndPoses) {
  std::mt19937 rng(20261214);
  for (int trial = 0; trial < 300; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(rng);
    const int n = std::vector<int>{6, 7, 12, 50, 240}[trial % 5];
    const Scene scene = testing::RandomScene3D(rng, camera, n);
    const LinearCalibrationResult r = CalibrateLinear(scene.points, camera.width(), camera.height());
    ASSERT_TRUE(r.IsUsable()) << "trial " << trial << ": " << r.message;
    SCOPED_TRACE("trial " + std::to_string(trial) + ", " + std::to_string(n) + " points");
    ExpectCameraNear(r.camera, camera, kExact);
    ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
    EXPECT_LE(r.rms_px, 1e-7);
  }
}

// The report's estimator written literally on raw coordinates with dynamic matrices: A (2N x 3),
// B (2N x 9), E = A^T A - A^T B (B^T B)^-1 B^T A (3.13), X2 = -(B^T B)^-1 B^T A X1.
struct NaiveSolution {
  Eigen::Matrix<double, 12, 1> I;
  double lambda;
};
NaiveSolution NaiveLagrange(const std::vector<PointObservation>& pts) {
  const int n = static_cast<int>(pts.size());
  Eigen::MatrixXd A(2 * n, 3), B(2 * n, 9);
  for (int i = 0; i < n; ++i) {
    const double xo = pts[i].object.x(), yo = pts[i].object.y(), zo = pts[i].object.z();
    const double Xp = pts[i].image.x(), Yp = pts[i].image.y();
    A.row(2 * i) << Xp * xo, Xp * yo, Xp * zo;
    B.row(2 * i) << -xo, -yo, -zo, 0, 0, 0, -1, 0, Xp;
    A.row(2 * i + 1) << Yp * xo, Yp * yo, Yp * zo;
    B.row(2 * i + 1) << 0, 0, 0, -xo, -yo, -zo, 0, -1, Yp;
  }
  const Eigen::MatrixXd BtB = B.transpose() * B;
  const Eigen::MatrixXd G = BtB.ldlt().solve(B.transpose() * A);
  const Eigen::Matrix3d E = A.transpose() * A - A.transpose() * B * G;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(E);
  Eigen::Vector3d X1 = eig.eigenvectors().col(0);
  Eigen::VectorXd X2 = -G * X1;
  if (X2(8) < 0) X1 = -X1, X2 = -X2;
  NaiveSolution s;
  s.I << X1, X2;
  s.lambda = eig.eigenvalues()(0);
  // The eigenvalue is the criterion at the solution (3.11).
  EXPECT_NEAR((A * X1 + B * X2).squaredNorm(), s.lambda, 1e-6 * s.lambda);
  return s;
}

TEST(CalibrateLinear, IsTheReportsEstimatorOnRawCoordinatesUnderNoise) {
  // Centring inside CalibrateLinear must not change the estimator: compare with the literal form
  // on noisy data (uniform +-2 px), where any other normalisation would give a different answer.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-2.0, 2.0);
  for (int trial = 0; trial < 20; ++trial) {
    Scene scene = testing::ReportScene();
    for (auto& p : scene.points) p.image += Eigen::Vector2d(noise(rng), noise(rng));
    const LinearCalibrationResult r = CalibrateLinear(scene.points, 256, 256);
    ASSERT_TRUE(r.IsUsable()) << r.message;
    const NaiveSolution s = NaiveLagrange(scene.points);
    const auto& I = s.I;
    // (3.14) on the naive I.
    const double xc = I.head<3>().dot(I.segment<3>(3)), yc = I.head<3>().dot(I.segment<3>(6));
    const double fx = std::sqrt(I.segment<3>(3).squaredNorm() - xc * xc);
    const double fy = std::sqrt(I.segment<3>(6).squaredNorm() - yc * yc);
    // The naive form loses digits to cancellation (E is a difference of ~1e12-sized terms);
    // 1e-6 is far below the noise effect (~1e-2 relative) but would catch any other estimator.
    EXPECT_LE(RelativeError(r.camera.fx(), fx), 1e-6);
    EXPECT_LE(RelativeError(r.camera.fy(), fy), 1e-6);
    EXPECT_LE(RelativeError(r.camera.cx(), xc), 1e-6);
    EXPECT_LE(RelativeError(r.camera.cy(), yc), 1e-6);
    EXPECT_LE(RelativeError(r.cam_from_object.translation.z(), I(11)), 1e-6);
    EXPECT_LE(RelativeError(r.lambda, s.lambda), 1e-5);
    EXPECT_GT(r.lambda, 0.0);
    EXPECT_GT(r.rms_px, 0.5);  // uniform +-2 px: per-point distance RMS ~ 1.6 px
    EXPECT_LT(r.rms_px, 2.5);
  }
}

TEST(CalibrateLinear, FewerThanSixPoints) {
  Scene scene = testing::ReportScene();
  scene.points.resize(5);
  const LinearCalibrationResult r = CalibrateLinear(scene.points, 256, 256);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find("needs at least 6 points, got 5"), std::string::npos) << r.message;
  EXPECT_FALSE(r.IsUsable());
}

TEST(CalibrateLinear, NonFiniteValues) {
  for (int which = 0; which < 4; ++which) {
    Scene scene = testing::ReportScene();
    const double bad = which % 2 ? std::numeric_limits<double>::infinity()
                                 : std::numeric_limits<double>::quiet_NaN();
    if (which < 2) scene.points[17].object.y() = bad;
    else scene.points[33].image.x() = bad;
    const LinearCalibrationResult r = CalibrateLinear(scene.points, 256, 256);
    EXPECT_EQ(r.status, Status::kInvalidInput) << which;
    EXPECT_NE(r.message.find("NaN or infinite"), std::string::npos) << r.message;
  }
}

TEST(CalibrateLinear, CoplanarPointsAreDegenerate) {
  std::mt19937 rng(3);
  const Camera camera = testing::RandomPinholeCamera(rng);
  const Scene scene = testing::RandomPlanarScene(rng, camera, 48);
  const LinearCalibrationResult r = CalibrateLinear(scene.points, camera.width(), camera.height());
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("coplanar"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("non-coplanar"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("homographies"), std::string::npos) << r.message;
  // A tilted plane that is not z = 0 in the object frame is detected too.
  Scene moved = scene;
  const Rigid3 object_from_other = Rigid3::FromRotationVector({0.3, -0.2, 0.5}, {10, 20, 30});
  for (auto& p : moved.points) p.object = object_from_other.Inverse() * p.object;
  EXPECT_EQ(CalibrateLinear(moved.points, camera.width(), camera.height()).status,
            Status::kDegenerate);
}

TEST(CalibrateLinear, CollinearPointsAreDegenerate) {
  const Camera camera = Camera::Rr0994(400, 500, 121, 141, 0, 256, 256);
  const Rigid3 pose = Rigid3::FromRotationVector({0.1, 0.2, 0.3}, {-10, 5, 500});
  std::vector<PointObservation> pts;
  for (int i = 0; i < 12; ++i) pts.push_back({Eigen::Vector3d(3.0 * i, 2.0 * i, -1.0 * i), {}});
  testing::ProjectAll(camera, pose, &pts);
  const LinearCalibrationResult r = CalibrateLinear(pts, 256, 256);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
}

// Pixels of points behind the camera through the pinhole formula (x/z, y/z with z < 0): consistent
// with one projection matrix, so only the depth test can reject them.
std::vector<PointObservation> PointsSomeBehind(const Camera& camera, int in_front, int behind) {
  std::mt19937 rng(11);
  std::vector<PointObservation> pts;
  auto add = [&](double z) {
    const Eigen::Vector3d x(testing::Uniform(rng, -100, 100), testing::Uniform(rng, -100, 100), z);
    const Eigen::Vector2d m = x.head<2>() / x.z();
    pts.push_back({x, camera.ImageFromNormalized(m)});
  };
  for (int i = 0; i < in_front; ++i) add(testing::Uniform(rng, 400, 600));
  for (int i = 0; i < behind; ++i) add(testing::Uniform(rng, -300, -200));
  return pts;
}

TEST(CalibrateLinear, PointsBehindTheCamera) {
  const Camera camera = Camera::Rr0994(400, 500, 121, 141, 0, 256, 256);
  const auto pts = PointsSomeBehind(camera, 20, 3);
  const LinearCalibrationResult r = CalibrateLinear(pts, 256, 256);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("3 of 23 points lie behind the camera"), std::string::npos) << r.message;
}

TEST(CalibrateLinear, NonPositiveImageSize) {
  const Scene scene = testing::ReportScene();
  EXPECT_EQ(CalibrateLinear(scene.points, 0, 256).status, Status::kInvalidInput);
}

// ---------------------------------------------------------------------------------------------
// EstimatePoseLinear

TEST(EstimatePoseLinear, ReportSetupRecoveredExactly) {
  const Scene scene = testing::ReportScene();
  const LinearPoseResult r = EstimatePoseLinear(scene.camera, scene.points);
  ASSERT_TRUE(r.IsUsable()) << r.message;
  ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
  EXPECT_LE(r.rms_px, 1e-8);
}

TEST(EstimatePoseLinear, ExactOnRandom3DScenes) {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 300; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(
        rng, trial % 2 ? CameraModelId::kOpenCv : CameraModelId::kRr0994);
    const int n = std::vector<int>{6, 9, 30, 240}[trial % 4];
    const Scene scene = testing::RandomScene3D(rng, camera, n);
    const LinearPoseResult r = EstimatePoseLinear(camera, scene.points);
    ASSERT_TRUE(r.IsUsable()) << "trial " << trial << ": " << r.message;
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
  }
}

TEST(EstimatePoseLinear, ExactOnRandomPlanarScenes) {
  std::mt19937 rng(78);
  for (int trial = 0; trial < 300; ++trial) {
    const Camera camera = testing::RandomPinholeCamera(rng);
    const int n = std::vector<int>{4, 5, 20, 48}[trial % 4];
    Scene scene = testing::RandomPlanarScene(rng, camera, n, 70.0, 0.0);
    if (trial % 3 == 0) {  // the plane need not be z = 0 of the object frame
      const Rigid3 object_from_other = Rigid3::FromRotationVector({0.3, -0.2, 0.5}, {10, 20, 30});
      for (auto& p : scene.points) p.object = object_from_other.Inverse() * p.object;
      scene.cam_from_object = scene.cam_from_object * object_from_other;
    }
    const LinearPoseResult r = EstimatePoseLinear(camera, scene.points);
    ASSERT_TRUE(r.IsUsable()) << "trial " << trial << ": " << r.message;
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
  }
}

TEST(EstimatePoseLinear, RemovesDistortion) {
  // The report's camera 2 (strong distortion, Kd = -3.5e-6) and an OpenCV camera with strong
  // radial and tangential terms: noise-free distorted pixels give the exact pose.
  const std::vector<Camera> cameras = {
      Camera::Rr0994(208, 296, 151, 146, -3.5e-6, 256, 256),
      Camera::OpenCv({.fx = 535.9, .fy = 535.9, .cx = 342.3, .cy = 235.6, .k1 = -0.2664,
                      .k2 = -0.0386, .p1 = 1.78e-3, .p2 = -2.8e-4, .k3 = 0.2384, .width = 640,
                      .height = 480})};
  std::mt19937 rng(9);
  for (const Camera& camera : cameras) {
    for (int trial = 0; trial < 20; ++trial) {
      const Scene scene = trial % 2 ? testing::RandomScene3D(rng, camera, 40)
                                    : testing::RandomPlanarScene(rng, camera, 40);
      const LinearPoseResult r = EstimatePoseLinear(camera, scene.points);
      ASSERT_TRUE(r.IsUsable()) << r.message;
      ExpectPoseNear(r.cam_from_object, scene.cam_from_object, kExact);
      EXPECT_LE(r.rms_px, 1e-7);
      // Without undistortion the estimate is off: the distortion matters in this test.
      Camera pinhole = camera;
      for (int k = 4; k < pinhole.NumParams(); ++k) pinhole.mutable_params()[k] = 0.0;
      const LinearPoseResult wrong = EstimatePoseLinear(pinhole, scene.points);
      if (wrong.IsUsable()) EXPECT_GT(wrong.rms_px, 0.05);
    }
  }
}

TEST(EstimatePoseLinear, BadInputs) {
  const Scene scene = testing::ReportScene();
  {  // < 6 non-coplanar points
    std::vector<PointObservation> pts(scene.points.begin(), scene.points.begin() + 5);
    pts[3] = scene.points[10];   // row 1
    pts[4] = scene.points[109];  // another stage: not coplanar
    const LinearPoseResult r = EstimatePoseLinear(scene.camera, pts);
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("needs at least 6 points, got 5"), std::string::npos) << r.message;
  }
  {  // planar view given 3 points
    std::vector<PointObservation> pts(scene.points.begin(), scene.points.begin() + 3);
    pts[2] = scene.points[9];  // not collinear
    const LinearPoseResult r = EstimatePoseLinear(scene.camera, pts);
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("needs at least 4 points, got 3"), std::string::npos) << r.message;
  }
  {  // NaN
    auto pts = scene.points;
    pts[3].image.y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(EstimatePoseLinear(scene.camera, pts).status, Status::kInvalidInput);
  }
  {  // collinear
    std::vector<PointObservation> pts(scene.points.begin(), scene.points.begin() + 8);  // one row
    const LinearPoseResult r = EstimatePoseLinear(scene.camera, pts);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
  }
  {  // invalid camera
    Camera bad = scene.camera;
    bad.mutable_params()[0] = -400;
    const LinearPoseResult r = EstimatePoseLinear(bad, scene.points);
    EXPECT_EQ(r.status, Status::kInvalidInput);
    EXPECT_NE(r.message.find("invalid camera"), std::string::npos) << r.message;
  }
  {  // behind the camera (3-D)
    const auto pts = PointsSomeBehind(scene.camera, 20, 4);
    const LinearPoseResult r = EstimatePoseLinear(scene.camera, pts);
    EXPECT_EQ(r.status, Status::kDegenerate);
    EXPECT_NE(r.message.find("4 of 24 points lie behind the camera"), std::string::npos)
        << r.message;
  }
  {  // behind the camera (planar): a plane crossing z = 0
    std::vector<PointObservation> pts;
    for (double x : {-100.0, -50.0, 0.0, 50.0, 100.0})
      for (double y : {-100.0, 0.0, 100.0}) {
        const Eigen::Vector3d p(x, y, 300.0 + 4.0 * x);  // z from -100 to 700
        pts.push_back({p, scene.camera.ImageFromNormalized(p.head<2>() / p.z())});
      }
    const LinearPoseResult r = EstimatePoseLinear(scene.camera, pts);
    EXPECT_EQ(r.status, Status::kDegenerate) << r.message;
    EXPECT_NE(r.message.find("behind the camera"), std::string::npos) << r.message;
  }
}

// EstimatePose starts from the linear pose without its depth pass: the nonlinear step finds the
// points behind the camera and reports the linear step's message.
TEST(EstimatePose, PointsBehindTheCameraNamedAsByTheLinearStep) {
  const Scene scene = testing::ReportScene();
  const auto pts = PointsSomeBehind(scene.camera, 20, 4);
  const PoseResult r = EstimatePose(scene.camera, pts);
  EXPECT_EQ(r.status, Status::kDegenerate);
  EXPECT_NE(r.message.find("4 of 24 points lie behind the camera"), std::string::npos) << r.message;
}

// The linear methods take "not coplanar" from the centred scatter matrix when it is clearly not
// flat and ask AnalysePointSet otherwise: across flatness ratios on both sides of the fast test
// (1e-6 in singular values) and of AnalysePointSet's threshold (1e-9), the decision is the same.
TEST(CalibrateLinear, CoplanarDecisionSameAsAnalysePointSet) {
  const Camera camera = Camera::Rr0994(400, 500, 121, 141, 0, 256, 256);
  const Rigid3 pose = Rigid3::FromRotationVector({0.2, 0.1, 0.3}, {-100, -120, 500});
  std::mt19937 rng(5);
  for (double flatness : {1e-2, 1e-5, 1e-6, 3e-7, 1e-7, 1e-8, 3e-9, 1e-9, 3e-10, 1e-12, 0.0}) {
    std::vector<PointObservation> pts;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 8; ++c)
        pts.push_back({Eigen::Vector3d(32.0 * c, 32.0 * r, 224.0 * flatness * testing::Uniform(rng, -1, 1)), {}});
    testing::ProjectAll(camera, pose, &pts);
    const bool coplanar = AnalysePointSet(pts).coplanar;
    const LinearCalibrationResult r = CalibrateLinear(pts, 256, 256);
    EXPECT_EQ(r.message.find("coplanar") != std::string::npos, coplanar)
        << "flatness " << flatness << ": " << r.message;
    if (flatness >= 1e-5) EXPECT_TRUE(r.IsUsable()) << r.message;
  }
}

}  // namespace
}  // namespace eyeinhand
