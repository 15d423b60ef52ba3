#include "eyeinhand/geometry/pose_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// A smooth trajectory with varying angular speed (so the speeds' correlation has one peak).
Rigid3 Trajectory(double t) {
  const Eigen::Vector3d w(0.6 * std::sin(0.7 * t) + 0.2 * std::sin(2.3 * t), 0.5 * std::cos(1.1 * t),
                          0.3 * std::sin(0.4 * t + 1.0) * std::sin(1.7 * t));
  return Rigid3(RotationFromVector(w), Eigen::Vector3d(100 * std::sin(0.5 * t), 50 * std::cos(0.3 * t), 20 * t));
}

std::vector<StampedPose> Sample(double t0, double t1, double dt, double clock_shift, const Rigid3& right,
                                double rot_noise, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<StampedPose> out;
  for (double t = t0; t < t1; t += dt) {
    const double tt = t + u(rng);
    StampedPose p;
    p.time = tt - clock_shift;  // this stream's clock reads clock_shift less than the true time
    p.pose = Trajectory(tt) * right;
    p.pose.rotation = RotationFromVector(rot_noise * Eigen::Vector3d(n(rng), n(rng), n(rng))) * p.pose.rotation;
    out.push_back(p);
  }
  return out;
}

TEST(PoseStream, InterpolationIsExactAtSamplesAndSlerpBetween) {
  std::vector<StampedPose> s(2);
  s[0].time = 1.0;
  s[1].time = 2.0;
  s[1].pose = Rigid3::FromRotationVector(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(10, 0, 0));
  const auto mid = InterpolatePose(s, 1.25, 10.0);
  ASSERT_TRUE(mid.has_value());
  EXPECT_LT((VectorFromRotation(mid->rotation) - Eigen::Vector3d(0, 0, 0.25)).norm(), 1e-15);
  EXPECT_LT((mid->translation - Eigen::Vector3d(2.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((InterpolatePose(s, 2.0, 10.0)->ToMatrix() - s[1].pose.ToMatrix()).norm(), 1e-15);
  EXPECT_FALSE(InterpolatePose(s, 2.01, 10.0).has_value());
  EXPECT_FALSE(InterpolatePose(s, 1.5, 0.5).has_value());  // gap of 1 s > max_gap
}

// Two streams of one rigid body pair (the second carries a fixed transform, as a camera on the
// hand does), sampled at 50 Hz and 30 Hz with jitter, the second's clock 0.137 s behind.
TEST(PoseStream, EstimatesAnInjectedClockOffset) {
  const Rigid3 hand_eye = Rigid3::FromRotationVector(Eigen::Vector3d(0.3, -1.2, 0.5), Eigen::Vector3d(40, 10, 80));
  const std::vector<StampedPose> a = Sample(0.0, 60.0, 0.02, 0.0, Rigid3(), 0.0, 0.0, 1);
  for (double rot_noise : {0.0, 0.002}) {
    const std::vector<StampedPose> b = Sample(3.0, 55.0, 1.0 / 30.0, 0.137, hand_eye, rot_noise, 0.002, 2);
    const TimeOffsetResult r = EstimateTimeOffset(a, b);
    ASSERT_EQ(r.status, Status::kOk) << r.message;
    // The grid is 5 ms with parabolic refinement; the sample jitter (+-2 ms) and the noise blur
    // the speed signal by a few ms at most.
    EXPECT_NEAR(r.offset, 0.137, 0.003) << "rotation noise " << rot_noise;
    EXPECT_GT(r.correlation, 0.9);
    // Aligned pairs satisfy the rigid relation b = a * hand_eye (interpolation error only).
    const auto pairs = AlignPoseStreams(a, b, r.offset, 0.1);
    ASSERT_GT(pairs.size(), 1000u);
    double worst_deg = 0.0;
    for (const auto& [pa, pb] : pairs)
      worst_deg = std::max(worst_deg, DegFromRad(AngleBetween((pa * hand_eye).rotation, pb.rotation)));
    // 3 ms of offset error at up to ~1 rad/s is 0.17 deg, plus 4 sd of the rotation noise.
    EXPECT_LT(worst_deg, 0.2 + 4.0 * DegFromRad(rot_noise) * std::sqrt(3.0));
  }
}

TEST(PoseStream, InvalidOptionsAndUnsortedStreamsAreReportedByStatus) {
  const std::vector<StampedPose> a = Sample(0.0, 10.0, 0.02, 0.0, Rigid3(), 0.0, 0.0, 1);
  TimeOffsetOptions bad;
  bad.grid_step = 0.0;
  std::string why;
  ASSERT_FALSE(bad.IsValid(&why));
  const TimeOffsetResult r = EstimateTimeOffset(a, a, bad);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_NE(r.message.find(why), std::string::npos) << r.message;
  std::vector<StampedPose> unsorted = a;
  std::swap(unsorted[3], unsorted[4]);
  const TimeOffsetResult u = EstimateTimeOffset(a, unsorted);
  EXPECT_EQ(u.status, Status::kInvalidInput);
  EXPECT_NE(u.message.find("strictly increasing"), std::string::npos) << u.message;
}

TEST(PoseStream, LargeOffsetWithinTheRangeAndNoOverlap) {
  const std::vector<StampedPose> a = Sample(0.0, 30.0, 0.02, 0.0, Rigid3(), 0.0, 0.0, 1);
  const std::vector<StampedPose> b = Sample(3.0, 25.0, 0.03, 2.5, Rigid3(), 0.0, 0.0, 2);
  TimeOffsetOptions o;
  o.max_offset = 3.0;
  const TimeOffsetResult r = EstimateTimeOffset(a, b, o);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.offset, 2.5, 0.003);
  const std::vector<StampedPose> far = Sample(100.0, 130.0, 0.03, 0.0, Rigid3(), 0.0, 0.0, 2);
  EXPECT_EQ(EstimateTimeOffset(a, far).status, Status::kDegenerate);
}

TEST(PoseStream, AStreamSpanningTooManyGridStepsIsRefusedBeforeAnyAllocation) {
  // Stamps in nanoseconds read as seconds, or one stamp off by 1e12: the grid would not fit an int
  // (the size was cast before it was checked: a negative grid size).
  const std::vector<StampedPose> a = Sample(0.0, 10.0, 0.02, 0.0, Rigid3(), 0.0, 0.0, 1);
  for (const double last : {1e7, 1e12, 1e300}) {
    std::vector<StampedPose> b = a;
    b.back().time = last;
    for (const bool swap : {false, true}) {
      const TimeOffsetResult r = swap ? EstimateTimeOffset(b, a) : EstimateTimeOffset(a, b);
      EXPECT_EQ(r.status, Status::kInvalidInput) << last;
      EXPECT_NE(r.message.find("5e7 grid steps"), std::string::npos) << r.message;
    }
  }
}

}  // namespace
}  // namespace eyeinhand
