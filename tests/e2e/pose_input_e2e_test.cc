// eyeinhand handeye --poses-format csv: two unsynchronised pose streams, time-aligned by the tool.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand::e2e {
namespace {

Rigid3 BaseFromWrist(double t) {
  const Eigen::Vector3d w(0.6 * std::sin(0.7 * t) + 0.2 * std::sin(2.3 * t) + 3.0, 0.5 * std::cos(1.1 * t),
                          0.4 * std::sin(0.4 * t + 1.0) * std::sin(1.7 * t));
  return Rigid3(RotationFromVector(w), Eigen::Vector3d(0.5 + 0.1 * std::sin(0.5 * t), 0.05 * std::cos(0.3 * t),
                                                       0.4 + 0.05 * std::sin(0.9 * t)));
}

std::string Line(double t, const Rigid3& p) {
  const Eigen::Quaterniond q(p.rotation);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.6f, %.12f, %.12f, %.12f, %.12f, %.12f, %.12f, %.12f\n", t, p.translation.x(),
                p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

// Robot at 50 Hz; the tracker gives the camera in the target frame at 30 Hz on a clock 0.1 s
// behind; metres on file, millimetres in the tool (--poses-scale 1000).
TEST(PoseInputCli, CsvStreamsAlignedAndSolved) {
  const Rigid3 wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.2, -0.1, 1.5), Eigen::Vector3d(0.05, -0.01, 0.08));
  const Rigid3 base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(3.1, 0, 0), Eigen::Vector3d(0.9, 0.1, 0));
  std::string robot, camera;
  for (double t = 0.0; t < 40.0; t += 0.02) robot += Line(t, BaseFromWrist(t));
  for (double t = 1.0; t < 39.0; t += 1.0 / 30.0)
    camera += Line(t - 0.1, base_from_object.Inverse() * BaseFromWrist(t) * wrist_from_cam);
  const auto dir = TempDir("pose_input");
  WriteFile((dir / "hand.csv").string(), robot);
  WriteFile((dir / "cam.csv").string(), camera);
  const CliResult r = RunCli("handeye --poses-format csv --robot-poses " + (dir / "hand.csv").string() +
                             " --camera-poses " + (dir / "cam.csv").string() +
                             " --poses-scale 1000 --method park --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto t = j["translation"];
  // Interpolation of a smooth trajectory between 20 ms samples and the offset estimate (a few ms
  // at < 1 rad/s): well under a millimetre on a 100 mm lever.
  EXPECT_NEAR(t[0].get<double>(), 50.0, 0.5);
  EXPECT_NEAR(t[1].get<double>(), -10.0, 0.5);
  EXPECT_NEAR(t[2].get<double>(), 80.0, 0.5);
  // Neither input nor a missing option is silently accepted.
  const CliResult bad = RunCli("handeye --poses-format csv --robot-poses " + (dir / "hand.csv").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("needs --robot-poses and --camera-poses"), std::string::npos) << bad.err;
  const CliResult both = RunCli("handeye data.json --poses-format moveit --poses x.json");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("one of them"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace eyeinhand::e2e
