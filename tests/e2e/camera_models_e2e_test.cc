// calibrate --model with the wide-angle models on the command line, and their camera files: ROS
// "equidistant" and Kalibr "pinhole-equidistant" / "ds" / "eucm" written and read back digit for
// digit; a format that has no such model is bad input without output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "board_views.h"
#include "cli_runner.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/camera_formats.h"
#include "eyeinhand/io/observations_json.h"

namespace eyeinhand::e2e {
namespace {

namespace fs = std::filesystem;

// Eight views of the board at ~200 mm, up to 75 degrees off the axis, 0.2 px Gaussian noise.
Observations WideViews(const Camera& truth, unsigned seed) { return BoardViews(truth, 8, 200.0, 10.0, 0.2, 75.0, seed); }

TEST(CameraModelsCli, WideAngleCalibrationWritesRosAndKalibrFiles) {
  const fs::path dir = TempDir("camera_models");
  struct Case {
    Camera truth;
    std::vector<std::pair<std::string, CameraFormat>> formats;  // --write-format, then detected
    std::string refused;                                        // a format without the model
  };
  const std::vector<Case> cases = {
      {Camera(CameraModelId::kFisheye, 1280, 960, {300, 301, 642, 478, 0.03, -0.01, 0.004, -0.001}),
       {{"ros", CameraFormat::kRosYaml}, {"kalibr", CameraFormat::kKalibrYaml},
        {"opencv-yaml", CameraFormat::kOpenCvYaml}},
       "visp"},
      {Camera(CameraModelId::kDoubleSphere, 1280, 960, {250, 251, 642, 478, -0.15, 0.58}),
       {{"kalibr", CameraFormat::kKalibrYaml}},
       "ros"},
      {Camera(CameraModelId::kEucm, 1280, 960, {300, 301, 642, 478, 0.6, 1.1}),
       {{"kalibr", CameraFormat::kKalibrYaml}},
       "opencv-yaml"}};
  for (const Case& c : cases) {
    const std::string model(CameraModelName(c.truth.model()));
    SCOPED_TRACE(model);
    const std::string obs = (dir / (model + "_obs.json")).string();
    WriteFile(obs, ObservationsToJson(WideViews(c.truth, 5)).dump() + "\n");
    const std::string result = (dir / (model + "_result.json")).string();
    const CliResult r = RunCli("calibrate --model " + model + " " + obs + " --out " + result);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Camera calibrated = ReadCamera(result);
    EXPECT_EQ(calibrated.model(), c.truth.model());
    for (const auto& [format, detected] : c.formats) {
      SCOPED_TRACE(format);
      const std::string out = (dir / (model + "_" + format + ".yaml")).string();
      const CliResult w =
          RunCli("calibrate --model " + model + " " + obs + " --write-format " + format + " --out " + out);
      ASSERT_EQ(w.exit_code, 0) << w.err;
      EXPECT_EQ(DetectCameraFormat(ReadFile(out)), detected);
      const Camera back = ReadCameraFile(out);
      EXPECT_EQ(back.model(), c.truth.model());
      EXPECT_EQ(back.params(), calibrated.params());  // 17 significant digits: exact
    }
    const std::string refused = (dir / (model + "_refused.txt")).string();
    const CliResult bad =
        RunCli("calibrate --model " + model + " " + obs + " --write-format " + c.refused + " --out " + refused);
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("cannot hold this camera: model " + model + " has no equivalent"), std::string::npos)
        << bad.err;
    EXPECT_EQ(LineCount(bad.err), 1);
    EXPECT_FALSE(fs::exists(refused));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand::e2e
