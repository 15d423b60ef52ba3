// Camera files of other tools on the command line: calibrate --out / --write-format, and every
// format read back by pose --camera (docs/formats.md, "Camera files of other tools").
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_runner.h"
#include "eyeinhand/io/camera_formats.h"
#include "support/datasets.h"
#include "eyeinhand/io/handeye_formats.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/sim/handeye_sim.h"

namespace eyeinhand::e2e {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

class InteropCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path calib1 = fs::path(EYEINHAND_SHARED_DATA_DIR) / "opencv_extra_calib1" / "calib1.dat";
    if (!fs::exists(calib1)) GTEST_SKIP() << "shared data not present";
    const OpenCvCalib1Dataset d = ReadOpenCvCalib1(calib1);
    Observations obs;
    obs.width = d.width;
    obs.height = d.height;
    obs.views = d.views;
    dir_ = TempDir("interop");
    obs_ = (dir_ / "obs.json").string();
    WriteFile(obs_, ObservationsToJson(obs).dump() + "\n");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
  std::string obs_;
};

TEST_F(InteropCli, CalibrateWritesEachFormatAndPoseReadsItBack) {
  const CliResult ref = RunCli("calibrate --model opencv " + obs_ + " --out " + Path("result.json"));
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  const Camera truth = ReadCamera(Path("result.json"));
  const CliResult pose_ref =
      RunCli("pose --format json --camera " + Path("result.json") + " " + obs_);
  ASSERT_EQ(pose_ref.exit_code, 0) << pose_ref.err;
  const json pose_ref_json = json::parse(pose_ref.out);

  struct Case {
    std::string file, args;
    CameraFormat format;
  };
  const std::vector<Case> cases = {
      {"cam.yml", "", CameraFormat::kOpenCvYaml},
      {"cam.xml", "", CameraFormat::kOpenCvXml},
      {"ros.yaml", "--write-format ros", CameraFormat::kRosYaml},
      {"cam.json", "", CameraFormat::kJson}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const CliResult r = RunCli("calibrate --model opencv " + obs_ + " --out " + Path(c.file) + " " + c.args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string text = ReadFile(Path(c.file));
    EXPECT_EQ(DetectCameraFormat(text), c.format);
    // The same camera, digit for digit.
    EXPECT_EQ(ReadCameraFile(Path(c.file)).params(), truth.params());
    const CliResult p = RunCli("pose --format json --camera " + Path(c.file) + " " + obs_);
    ASSERT_EQ(p.exit_code, 0) << p.err;
    ASSERT_TRUE(pose_ref_json.contains("views"));
    EXPECT_EQ(json::parse(p.out)["views"], pose_ref_json["views"]);
  }
}

TEST_F(InteropCli, AFormatThatCannotHoldTheCameraFailsWithoutOutput) {
  // The rr0994 model's kd with fx != fy has no OpenCV equivalent; Kalibr's radtan has no k3.
  const CliResult rr = RunCli("calibrate " + obs_ + " --out " + Path("rr.yml"));
  EXPECT_EQ(rr.exit_code, 2);
  EXPECT_NE(rr.err.find(Path("rr.yml") + ": opencv-yaml cannot hold this camera: model rr0994 with kd = "),
            std::string::npos)
      << rr.err;
  EXPECT_EQ(LineCount(rr.err), 1);
  EXPECT_FALSE(fs::exists(Path("rr.yml")));
  const CliResult kalibr =
      RunCli("calibrate --model opencv " + obs_ + " --write-format kalibr --out " + Path("k.yaml"));
  EXPECT_EQ(kalibr.exit_code, 2);
  EXPECT_NE(kalibr.err.find("kalibr cannot hold this camera: k3 = "), std::string::npos) << kalibr.err;
  EXPECT_FALSE(fs::exists(Path("k.yaml")));
  // With k3 fixed at 0 radtan holds it.
  const CliResult k3 = RunCli("calibrate --model opencv --fix k3 " + obs_ +
                              " --write-format kalibr --out " + Path("k.yaml"));
  EXPECT_EQ(k3.exit_code, 0) << k3.err;
  EXPECT_EQ(ReadCameraFile(Path("k.yaml")).Param("k3"), 0.0);
}

TEST_F(InteropCli, UnknownExtensionAndMissingOutAreUsageErrors) {
  const CliResult ext = RunCli("calibrate " + obs_ + " --out " + Path("cam.txt"));
  EXPECT_EQ(ext.exit_code, 2);
  EXPECT_NE(ext.err.find("unknown extension"), std::string::npos) << ext.err;
  const CliResult no_out = RunCli("calibrate " + obs_ + " --write-format ros");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.err.find("--write-format needs --out"), std::string::npos) << no_out.err;
  const CliResult bad = RunCli("calibrate " + obs_ + " --write-format colmap --out " + Path("c.txt"));
  EXPECT_EQ(bad.exit_code, 2);
  WriteFile(Path("bad.yml"), "%YAML:1.0\n---\nimage_width: 640\n");
  const CliResult pose = RunCli("pose --camera " + Path("bad.yml") + " " + obs_);
  EXPECT_EQ(pose.exit_code, 2);
  EXPECT_NE(pose.err.find(Path("bad.yml")), std::string::npos) << pose.err;
}

TEST(InteropHandEyeCli, RosAndVispOutputsCarryTheSameTransformInMetres) {
  HandEyeSimOptions o;
  o.num_poses = 10;
  o.camera_rotation_sd_deg = 0.05;
  o.camera_translation_sd = 0.2;
  const HandEyeSimScene s = SimulateHandEye(o);
  const fs::path dir = TempDir("interop_handeye");
  const std::string data = (dir / "data.json").string();
  WriteFile(data, HandEyeDataToJson(s.poses, nullptr).dump());
  const std::string x = (dir / "x.json").string();
  ASSERT_EQ(RunCli("handeye " + data + " --out " + x).exit_code, 0);
  const nlohmann::json xj = nlohmann::json::parse(ReadFile(x));
  const Eigen::Vector3d t_mm(xj["translation"][0], xj["translation"][1], xj["translation"][2]);

  const std::string ros = (dir / "x.launch.txt").string();
  const CliResult r = RunCli("handeye " + data + " --write-format ros --parent-frame panda_link8 --out " + ros);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = ReadFile(ros);
  const std::string head = "rosrun tf2_ros static_transform_publisher ";
  const std::size_t at = text.find(head);
  ASSERT_NE(at, std::string::npos) << text;
  std::istringstream line(text.substr(at + head.size()));
  Eigen::Vector3d t_m;
  line >> t_m.x() >> t_m.y() >> t_m.z();
  EXPECT_LT((t_m * 1000.0 - t_mm).norm(), 1e-9 * t_mm.norm());
  EXPECT_NE(text.find("panda_link8 camera_optical_frame"), std::string::npos);
  EXPECT_NE(text.find("<joint name=\"panda_link8_to_camera_optical_frame\" type=\"fixed\">"),
            std::string::npos);

  const std::string visp = (dir / "eMc.yaml").string();
  ASSERT_EQ(RunCli("handeye " + data + " --write-format visp --units mm --out " + visp).exit_code, 0);
  EXPECT_NE(ReadFile(visp).find("rows: 6\ncols: 1\ndata:\n  - ["), std::string::npos);

  const std::string previous = ReadFile(ros);
  const CliResult bad = RunCli("handeye " + data + " --write-format ros --child-frame 'a b' --out " + ros);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("child frame 'a b'"), std::string::npos) << bad.err;
  EXPECT_EQ(ReadFile(ros), previous);  // a failed run leaves the previous output byte-identical
  fs::remove_all(dir);
}

// Runs `args` with stdout and stderr on a pseudo-terminal (util-linux `script`); returns what the
// terminal received.
std::string RunOnTerminal(const std::string& args, const fs::path& dir) {
  const std::string out = (dir / "tty.txt").string();
  const std::string cmd = "script -qfec \"" + std::string(EYEINHAND_CLI) + " " + args + "\" /dev/null > " +
                          out + " 2>&1 </dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return ReadFile(out);
}

TEST(InteropProgress, LineOnATerminalOnlyAndNotWithQuiet) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no `script` (util-linux)";
  if (std::system("script -qec true /dev/null >/dev/null 2>&1 </dev/null") != 0)
    GTEST_SKIP() << "`script` cannot open a pseudo-terminal here (no /dev/pts)";
  const fs::path dir = TempDir("interop_progress");
  const std::string args = "simulate --table 3.2 --trials 12000";  // several seconds: the line appears after ~1 s
  const std::string tty = RunOnTerminal(args, dir);
  const std::size_t line = tty.find("\r\033[Ksimulate: Table 3.2");
  ASSERT_NE(line, std::string::npos) << tty.substr(0, 300);
  EXPECT_NE(tty.find("/48000 ("), std::string::npos);
  // Erased before the table is printed: what follows the last erase is the output, not progress.
  const std::size_t last_erase = tty.rfind("\033[K") + 3;
  EXPECT_NE(tty.compare(last_erase, 9, "simulate:"), 0) << tty.substr(last_erase, 80);
  EXPECT_NE(tty.find("Table 3.2", last_erase), std::string::npos);
  EXPECT_EQ(RunOnTerminal(args + " --quiet", dir).find("\033[K"), std::string::npos);
  // Not a terminal: nothing on stderr.
  const CliResult files = RunCli(args);
  EXPECT_EQ(files.exit_code, 0);
  EXPECT_EQ(files.err, "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand::e2e
