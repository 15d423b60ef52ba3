// The output guard of every command (apps/eyeinhand/output_guard.h): an output naming an input (same
// path, hard link, symbolic link, "sub/../x"), a failed run, a killed run, a full disk, a failing
// stdout. In every case the inputs and any previous output stay byte-identical, no partial or
// temporary file is left, and nothing is printed on stdout when the command fails.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/sim/handeye_sim.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

// Inputs for every command, made once through the CLI itself (render -> detect -> calibrate, zeros
// -> IDENTIFY.json, a simulated hand-eye scene -> DATA.json -> handeye -> X.json).
class OutputGuard : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(TempDir("guard"));
    WriteFile(P("cam.json"),
              R"({"model": "rr0994", "fx": 400, "fy": 500, "cx": 121, "cy": 141, "kd": 0, "image_size": [256, 256]})");
    WriteFile(P("pose.json"), R"({"rotation_vector_deg": [14.912, 16.920, 31.362], "translation": [-100, -120, 500]})");
    std::string images, stages;
    for (int s = 0; s < 5; ++s) {
      const std::string img = P("s" + std::to_string(s) + ".png");
      ASSERT_EQ(RunCli("render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --stage " +
                       std::to_string(s) + " --out " + img)
                    .exit_code,
                0);
      images += " " + img;
      stages += (s ? "," : "") + std::to_string(s);
    }
    ASSERT_EQ(RunCli("detect" + images + " --stages " + stages + " --merge report --out " + P("obs.json")).exit_code, 0);
    ASSERT_EQ(RunCli("calibrate " + P("obs.json") + " --out " + P("result.json")).exit_code, 0);
    HandEyeSimOptions o;
    o.num_poses = 8;
    const HandEyeSimScene scene = SimulateHandEye(o);
    WriteFile(P("data.json"), HandEyeDataToJson(scene.poses).dump());
    ASSERT_EQ(RunCli("handeye " + P("data.json") + " --out " + P("x.json")).exit_code, 0);
    ASSERT_EQ(RunCli("zeros --simulate --configurations 10 --write-identify-data " + P("ident.json")).exit_code, 0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string P(const std::string& name) { return (*dir_ / name).string(); }

  // Every command with one output option, written as "{OUT}", and the inputs it reads.
  struct Case {
    std::string name, command;
    std::vector<std::string> inputs;
  };
  static std::vector<Case> Cases() {
    return {
        {"calibrate", "calibrate " + P("obs.json") + " --out {OUT}", {"obs.json"}},
        {"pose", "pose --camera " + P("cam.json") + " " + P("obs.json") + " --out {OUT}", {"cam.json", "obs.json"}},
        {"detect", "detect " + P("s0.png") + " --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out {OUT}",
         {"s0.png", "cam.json", "pose.json"}},
        {"render", "render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out " + P("r.png") +
                       " --truth {OUT}",
         {"cam.json", "pose.json"}},
        {"render-image", "render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out {OUT}.png",
         {}},
        {"handeye", "handeye " + P("data.json") + " --out {OUT}", {"data.json"}},
        {"validate", "validate " + P("data.json") + " --handeye " + P("x.json") + " --out {OUT}",
         {"data.json", "x.json"}},
        {"identify", "identify " + P("ident.json") + " --out {OUT}", {"ident.json"}},
        {"diff", "diff " + P("cam.json") + " " + P("cam.json") + " --out {OUT}", {"cam.json"}},
        {"zeros", "zeros --simulate --configurations 10 --robot " + P("robot.json") + " --write-identify-data {OUT}",
         {"robot.json"}},
    };
  }
  static std::string With(std::string command, const std::string& out) {
    const auto at = command.find("{OUT}");
    return command.replace(at, 5, out);
  }
  static std::vector<std::string> Snapshot(const std::vector<std::string>& names) {
    std::vector<std::string> v;
    for (const std::string& n : names) v.push_back(ReadFile(P(n)));
    return v;
  }
  static int TempFilesIn(const fs::path& d) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(d)) n += e.path().filename().string().ends_with(".eyeinhand-tmp");
    return n;
  }

  static fs::path* dir_;
};
fs::path* OutputGuard::dir_ = nullptr;

// --out naming an input by the same path, a hard link, a symbolic link or a longer path: exit 2,
// nothing written, nothing on stdout.
TEST_F(OutputGuard, OutputNamingAnInputIsRefused) {
  for (const Case& c : Cases()) {
    if (c.inputs.empty()) continue;
    for (const std::string& input : c.inputs) {
      if (input == "robot.json") continue;  // covered below with a real ROBOT.json
      const std::string in = P(input);
      fs::create_directories(*dir_ / "sub");
      fs::remove(P("hard"));
      fs::remove(P("soft"));
      fs::create_hard_link(in, P("hard"));
      fs::create_symlink(in, P("soft"));
      const std::vector<std::string> aliases = {in, P("hard"), P("soft"), (*dir_ / "sub" / ".." / input).string()};
      const std::vector<std::string> before = Snapshot(c.inputs);
      for (const std::string& alias : aliases) {
        SCOPED_TRACE(c.name + " --out " + alias);
        const CliResult r = RunCli(With(c.command, alias));
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_NE(r.err.find("is the input file"), std::string::npos) << r.err;
        EXPECT_EQ(LineCount(r.err), 1) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
        EXPECT_EQ(Snapshot(c.inputs), before);
        EXPECT_EQ(TempFilesIn(*dir_), 0);
      }
    }
  }
}

TEST_F(OutputGuard, ZerosWriteIdentifyDataOverItsRobotFileIsRefused) {
  const std::string robot = P("robot.json");
  WriteFile(robot, nlohmann::json::parse(ReadFile(P("ident.json")))["robot"].dump(1));
  const std::string before = ReadFile(robot);
  const CliResult r = RunCli("zeros --simulate --configurations 10 --robot " + robot + " --write-identify-data " + robot);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(ReadFile(robot), before);
}

// Two outputs of one run naming the same file, and --out "".
TEST_F(OutputGuard, OutputsMustDifferAndNotBeEmpty) {
  CliResult r = RunCli("render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out " + P("t.png") +
                       " --truth " + P("t.png"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is also --out"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(P("t.png")));
  for (const Case& c : Cases()) {
    if (c.name == "render-image" || c.name == "zeros") continue;
    SCOPED_TRACE(c.name);
    r = RunCli(With(c.command, "\"\""));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("empty path"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  r = RunCli("demo --out \"\"");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // An output that is a folder, or in a folder that does not exist.
  fs::create_directories(P("sub"));
  r = RunCli("calibrate " + P("obs.json") + " --out " + P("sub"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  r = RunCli("calibrate " + P("obs.json") + " --out " + P("missing/out.json"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

// A failed run (bad input given after a good one wrote --out) leaves the previous output
// byte-identical, prints nothing on stdout and leaves no temporary file.
TEST_F(OutputGuard, FailedRunKeepsThePreviousOutput) {
  WriteFile(P("bad.json"), "{\"views\": [}");
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"calibrate " + P("obs.json") + " --out {OUT}", "calibrate " + P("bad.json") + " --out {OUT}"},
      {"pose --camera " + P("cam.json") + " " + P("obs.json") + " --out {OUT}",
       "pose --camera " + P("bad.json") + " " + P("obs.json") + " --out {OUT}"},
      {"detect " + P("s0.png") + " --out {OUT}", "detect " + P("bad.json") + " --out {OUT}"},
      {"handeye " + P("data.json") + " --out {OUT}", "handeye " + P("bad.json") + " --out {OUT}"},
      {"validate " + P("data.json") + " --handeye " + P("x.json") + " --out {OUT}",
       "validate " + P("bad.json") + " --handeye " + P("x.json") + " --out {OUT}"},
      {"identify " + P("ident.json") + " --out {OUT}", "identify " + P("bad.json") + " --out {OUT}"},
      {"render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out {OUT}",
       "render --camera " + P("bad.json") + " --pose " + P("pose.json") + " --out {OUT}"},
      {"zeros --simulate --configurations 10 --write-identify-data {OUT}",
       "zeros --simulate --configurations 10 --robot " + P("bad.json") + " --write-identify-data {OUT}"},
  };
  for (const auto& [good, bad] : runs) {
    const std::string out = P("prev") + (good.rfind("render", 0) == 0 ? ".png" : ".json");
    SCOPED_TRACE(bad);
    ASSERT_EQ(RunCli(With(good, out)).exit_code, 0);
    const std::string before = ReadFile(out);
    ASSERT_FALSE(before.empty());
    const CliResult r = RunCli(With(bad, out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(ReadFile(out), before);
    EXPECT_EQ(TempFilesIn(*dir_), 0);
    fs::remove(out);
    fs::remove(out + ".truth.json");
  }
}

// stdout that cannot be written (a full device) is exit 2, and the output file is not committed.
TEST_F(OutputGuard, StdoutWriteErrorIsExit2) {
  const std::string out = P("full.json");
  const int code = std::system((std::string(EYEINHAND_CLI) + " calibrate " + P("obs.json") + " --out " + out +
                                " >/dev/full 2>/dev/null")
                                   .c_str());
  ASSERT_TRUE(WIFEXITED(code));
  EXPECT_EQ(WEXITSTATUS(code), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(TempFilesIn(*dir_), 0);
  for (const std::string cmd : {"robot fk --joints-deg 0,0,0,0,0,0", "simulate --table 3.3 --trials 2"}) {
    const int c = std::system((std::string(EYEINHAND_CLI) + " " + cmd + " >/dev/full 2>/dev/null").c_str());
    EXPECT_EQ(WEXITSTATUS(c), 2) << cmd;
  }
}

// A temporary left by a killed run (its process gone) is removed by the next run writing that file;
// SIGKILL at any time during a run leaves the previous output intact.
TEST_F(OutputGuard, KilledRunLeavesThePreviousOutputAndItsTemporaryIsCleaned) {
  const std::string out = P("kill.png");
  ASSERT_EQ(RunCli("render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out " + out).exit_code, 0);
  const std::string before = ReadFile(out), truth_before = ReadFile(out + ".truth.json");
  // A large blurred 16-bit image: rendering and encoding take long enough to be killed mid-way.
  const std::string slow = std::string(EYEINHAND_CLI) + " render --camera " + P("cam.json") + " --pose " +
                           P("pose.json") + " --width 3000 --height 3000 --bit-depth 16 --blur 3 --noise 2 --out " + out;
  for (const char* delay : {"0.05", "0.2", "0.5", "1", "2"}) {
    const int c = std::system(("timeout -s KILL " + std::string(delay) + " " + slow + " >/dev/null 2>&1").c_str());
    (void)c;
    SCOPED_TRACE(delay);
    const std::string now = ReadFile(out);
    // Either the kill came first (the previous file intact) or the run completed (a whole new file).
    if (now != before) {
      const int detect = RunCli("detect " + out + " --format json").exit_code;  // 2 would be a bad image
      EXPECT_TRUE(detect == 0 || detect == 3) << detect;
      ASSERT_EQ(RunCli("render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out " + out).exit_code, 0);
    }
    EXPECT_EQ(ReadFile(out), before);
    EXPECT_EQ(ReadFile(out + ".truth.json"), truth_before);
  }
  // A temporary of a process that no longer exists (pid 2^22 + 1 is above Linux's pid_max default).
  const fs::path stale = *dir_ / ".kill.png.4194305.12345.eyeinhand-tmp";
  WriteFile(stale.string(), "partial");
  ASSERT_EQ(RunCli("render --camera " + P("cam.json") + " --pose " + P("pose.json") + " --out " + out).exit_code, 0);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(TempFilesIn(*dir_), 0);
}

// A full disk (a 64 KiB tmpfs when mounting is permitted, else a file-size limit of 16 KiB): exit 2
// with the reason, the previous output intact, no temporary left.
TEST_F(OutputGuard, FullDiskKeepsThePreviousOutput) {
  const fs::path small = *dir_ / "small";
  fs::create_directories(small);
  const bool mounted = getuid() == 0 && mount("tmpfs", small.c_str(), "tmpfs", 0, "size=64k") == 0;
  const std::string out = (small / "big.png").string();
  WriteFile(out, "previous");
  const std::string limit = mounted ? "" : "ulimit -f 16; ";
  const std::string cmd = limit + std::string(EYEINHAND_CLI) + " render --camera " + P("cam.json") + " --pose " +
                          P("pose.json") + " --width 1024 --height 1024 --noise 20 --out " + out + " --truth " +
                          P("big.truth.json") + " >" + P("full.stdout") + " 2>" + P("full.stderr");
  const int c = std::system(("bash -c '" + cmd + "'").c_str());
  const std::string err = ReadFile(P("full.stderr"));
  EXPECT_TRUE(WIFEXITED(c));
  EXPECT_EQ(WEXITSTATUS(c), 2) << err;
  EXPECT_NE(err.find(mounted ? "No space left on device" : "File too large"), std::string::npos) << err;
  EXPECT_TRUE(ReadFile(P("full.stdout")).empty());
  EXPECT_EQ(ReadFile(out), "previous");
  EXPECT_EQ(TempFilesIn(small), 0);
  EXPECT_FALSE(fs::exists(P("big.truth.json")));
  if (mounted) umount(small.c_str());
}

// An unwritable folder: exit 2 naming the file, the previous output intact.
TEST_F(OutputGuard, UnwritableFolder) {
  const fs::path ro = *dir_ / "ro";
  fs::create_directories(ro);
  const std::string out = (ro / "r.json").string();
  WriteFile(out, "previous");
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  // root ignores permissions: run as nobody when we are root and setpriv exists, else as ourselves.
  const std::string as = getuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
  fs::permissions(*dir_, fs::perms::all, fs::perm_options::add);
  fs::permissions(P("obs.json"), fs::perms::others_read, fs::perm_options::add);
  if (!as.empty() && std::system((as + std::string(EYEINHAND_CLI) + " --version >/dev/null 2>&1").c_str()) != 0) {
    fs::permissions(ro, fs::perms::owner_all);
    GTEST_SKIP() << "running as root and cannot run the CLI as another user";
  }
  const int c = std::system((as + std::string(EYEINHAND_CLI) + " calibrate " + P("obs.json") + " --out " + out +
                             " >/dev/null 2>" + P("ro.stderr"))
                                .c_str());
  const std::string err = ReadFile(P("ro.stderr"));
  EXPECT_EQ(WEXITSTATUS(c), 2) << err;
  EXPECT_NE(err.find(out + ": cannot write output file"), std::string::npos) << err;
  EXPECT_EQ(ReadFile(out), "previous");
  fs::permissions(ro, fs::perms::owner_all);
}

}  // namespace
}  // namespace eyeinhand::e2e
