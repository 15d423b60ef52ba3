#include "eyeinhand/geometry/rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/testing/numeric_diff.h"
#include "eyeinhand/testing/random.h"

namespace eyeinhand {
namespace {

using testing::RandomUnitVector;

// Angles on which the conversions are stressed: identity, tiny, generic, near and at pi.
const double kAngles[] = {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.1, 1.0, 2.0, 3.0, kPi - 1e-3,
                          kPi - 1e-6, kPi - 1e-9, kPi};

TEST(Rotation, AxisAngleRoundTripOverWholeRange) {
  std::mt19937 rng(1);
  for (double angle : kAngles) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Vector3d u = RandomUnitVector(rng);
      const Eigen::Matrix3d r = RotationFromAxisAngle(u, angle);
      EXPECT_TRUE(IsRigid(r, 1e-14));
      const AxisAngle aa = AxisAngleFromRotation(r);
      EXPECT_NEAR(aa.angle, angle, 2e-15 * (1.0 + angle) + (angle > 3.0 ? 5e-8 : 0.0))
          << "angle " << angle;
      // The rotation rebuilt from the recovered (U, theta) equals the original.
      EXPECT_LT((RotationFromAxisAngle(aa.axis, aa.angle) - r).cwiseAbs().maxCoeff(), 1e-14)
          << "angle " << angle;
      if (angle > 1e-6 && angle < kPi - 1e-6) EXPECT_LT((aa.axis - u).norm(), 1e-9) << angle;
    }
  }
}

TEST(Rotation, ReportFormulasMatchEigen) {
  // (1.5) against Eigen's AngleAxis, and (1.6) is the trace formula (not the OCR's product).
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u = RandomUnitVector(rng);
    const double t = std::uniform_real_distribution<double>(0.0, kPi)(rng);
    const Eigen::Matrix3d ref = Eigen::AngleAxisd(t, u).toRotationMatrix();
    EXPECT_LT((RotationFromAxisAngle(u, t) - ref).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(0.5 * (ref.trace() - 1.0), std::cos(t), 1e-15);
  }
}

TEST(Rotation, VectorRoundTripAndExpMatchesAxisAngle) {
  std::mt19937 rng(3);
  for (double angle : kAngles) {
    for (int trial = 0; trial < 30; ++trial) {
      const Eigen::Vector3d v = angle * RandomUnitVector(rng);
      const Eigen::Matrix3d r = RotationFromVector(v);
      if (angle > 0.0)
        EXPECT_LT((r - RotationFromAxisAngle(v, angle)).cwiseAbs().maxCoeff(), 1e-15);
      const Eigen::Vector3d back = VectorFromRotation(r);
      EXPECT_LT((RotationFromVector(back) - r).cwiseAbs().maxCoeff(), 1e-14);
      if (angle < kPi - 1e-6) EXPECT_LT((back - v).norm(), 1e-14 + 1e-9 * angle) << angle;
    }
  }
}

TEST(Rotation, ProjectToSO3IsNearestRotation) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1e-3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d r = RotationFromVector(2.0 * RandomUnitVector(rng));
    Eigen::Matrix3d noisy = r;
    for (int k = 0; k < 9; ++k) noisy(k) += n(rng);
    const Eigen::Matrix3d p = ProjectToSO3(noisy);
    EXPECT_TRUE(IsRigid(p, 1e-13));
    // Closer to the noisy matrix than the true rotation is (it is the Frobenius-nearest).
    EXPECT_LE((p - noisy).norm(), (r - noisy).norm() + 1e-15);
    EXPECT_LT(AngleBetween(p, r), 1e-2);
  }
  // A reflection-contaminated input still gives det +1.
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
  flip(2, 2) = -1.0;
  EXPECT_GT(ProjectToSO3(flip).determinant(), 0.0);
}

TEST(Rotation, LeftJacobianMatchesNumericDerivative) {
  std::mt19937 rng(5);
  for (double angle : {1e-9, 1e-3, 0.5, 2.0, 3.0}) {
    const Eigen::Vector3d v = angle * RandomUnitVector(rng);
    const Eigen::Vector3d x = RandomUnitVector(rng) * 3.0;
    auto f = [&](const Eigen::VectorXd& w) -> Eigen::VectorXd {
      return RotationFromVector(w.head<3>()) * x;
    };
    const Eigen::MatrixXd numeric = testing::NumericJacobian(f, v);
    const Eigen::Matrix3d analytic = -Skew(RotationFromVector(v) * x) * LeftJacobianSO3(v);
    EXPECT_LT(testing::RelativeMaxError(analytic, numeric), 1e-8) << angle;
    EXPECT_LT((LeftJacobianSO3(v) * InverseLeftJacobianSO3(v) - Eigen::Matrix3d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
  }
}

TEST(Rigid3, CompositionInverseAndMatrixRoundTrip) {
  std::mt19937 rng(6);
  for (int i = 0; i < 100; ++i) {
    const Rigid3 a_from_b = Rigid3::FromRotationVector(2.5 * RandomUnitVector(rng), 100.0 * RandomUnitVector(rng));
    const Rigid3 b_from_c = Rigid3::FromRotationVector(1.5 * RandomUnitVector(rng), 10.0 * RandomUnitVector(rng));
    const Eigen::Vector3d x_in_c = RandomUnitVector(rng) * 7.0;
    // (1.2): a_from_b * b_from_c maps like applying both.
    EXPECT_LT(((a_from_b * b_from_c) * x_in_c - a_from_b * (b_from_c * x_in_c)).norm(), 1e-12);
    // (1.3)
    const Rigid3 id = a_from_b * a_from_b.Inverse();
    EXPECT_LT((id.ToMatrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_EQ(Rigid3::FromMatrix(a_from_b.ToMatrix()).ToMatrix(), a_from_b.ToMatrix());
    EXPECT_EQ(Rigid3::FromMatrix(a_from_b.ToMatrix3x4()).ToMatrix(), a_from_b.ToMatrix());
    EXPECT_NEAR(RotationDistance(a_from_b, a_from_b * Rigid3::FromRotationVector({0, 0, 0.25}, {0, 0, 0})),
                0.25, 1e-12);
  }
}

}  // namespace
}  // namespace eyeinhand
