// detect with an AprilGrid TARGET.json: a rendered grid (JPEG-free PNG written by the library) to
// OBS.json with Kalibr's object coordinates; bad target keys; too few corners.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/target/circles_asymmetric.h"
#include "eyeinhand/image/render_aprilgrid.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;
using namespace e2e;
using json = nlohmann::json;

TEST(AprilGridE2e, RenderedGridToObservations) {
  const fs::path dir = TempDir("aprilgrid");
  const AprilGridTarget target{4, 5, 0.03, 0.3};
  const Camera camera = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5,
                                        .width = 640, .height = 480});
  Rigid3 pose;
  pose.rotation = Eigen::Vector3d(1, -1, -1).asDiagonal();
  pose.translation = Eigen::Vector3d(0.5 * -0.186, 0.5 * 0.147, 0.4);
  RenderOptions ro;
  ro.blur_sigma_px = 0.8;
  ro.noise_sigma = 1.0;
  const AprilGridRenderResult truth = RenderAprilGrid(camera, pose, target, ro);
  ASSERT_TRUE(truth.IsUsable()) << truth.message;
  ASSERT_TRUE(WriteImage((dir / "grid.png").string(), truth.image).IsUsable());
  WriteFile((dir / "target.json").string(),
            R"({"type": "aprilgrid", "tagRows": 4, "tagCols": 5, "tagSize": 0.03, "tagSpacing": 0.3, "units": "m"})");
  const CliResult r = RunCli("detect " + (dir / "grid.png").string() + " --target " + (dir / "target.json").string() +
                             " --format json --out " + (dir / "obs.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["images"][0]["found"].get<int>(), 80);
  const json obs = json::parse(ReadFile((dir / "obs.json").string()));
  ASSERT_EQ(obs["views"].size(), 1u);
  ASSERT_EQ(obs["views"][0]["points"].size(), 80u);
  for (const json& p : obs["views"][0]["points"]) {
    // Find the corner by its object point; its image point is the rendered truth.
    const Eigen::Vector3d o(p["object"][0], p["object"][1], p["object"][2]);
    int index = -1;
    for (int i = 0; i < target.NumCorners(); ++i)
      if ((target.Corner(i) - o).norm() < 1e-12) index = i;
    ASSERT_GE(index, 0);
    EXPECT_LT((Eigen::Vector2d(p["image"][0], p["image"][1]) - truth.corner_px[index]).norm(), 0.2) << index;
  }
  // Unknown key, and a grid too small for the tags: exit 2 naming the field; no output written.
  WriteFile((dir / "bad.json").string(), R"({"type": "aprilgrid", "tagRows": 4, "tagCols": 5, "tagSize": 0.03, "spacing": 0.3})");
  const CliResult bad = RunCli("detect " + (dir / "grid.png").string() + " --target " + (dir / "bad.json").string() +
                               " --out " + (dir / "obs2.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown key 'spacing' in an aprilgrid target"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "obs2.json"));
  // A blank image: no tag, exit 3.
  ASSERT_TRUE(WriteImage((dir / "blank.png").string(), GrayImage(64, 64, 255, 200)).IsUsable());
  const CliResult none = RunCli("detect " + (dir / "blank.png").string() + " --target " + (dir / "target.json").string());
  EXPECT_EQ(none.exit_code, 3);
  EXPECT_NE(none.err.find("no tag of the AprilGrid found"), std::string::npos) << none.err;
  fs::remove_all(dir);
}

TEST(CirclesAsymmetricE2e, RenderedGridToObservations) {
  const fs::path dir = TempDir("circles_asym");
  const AsymmetricCircleGridTarget target{5, 4, 15.0, 5.0};
  const Camera camera = Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5,
                                        .width = 640, .height = 480});
  Rigid3 pose;  // front view (OpenCV's frame: z_o into the board)
  pose.translation = Eigen::Vector3d(-52.5, -30, 400);
  std::vector<PlanarPolygon> disks;
  for (int k = 0; k < target.NumDisks(); ++k) {
    PlanarPolygon p;
    for (int v = 0; v < 96; ++v)
      p.vertices.emplace_back(target.Centre(k).x() + 5.0 * std::cos(2 * M_PI * v / 96),
                              target.Centre(k).y() + 5.0 * std::sin(2 * M_PI * v / 96));
    disks.push_back(p);
  }
  const PlanarRenderResult img = RenderPlanarPolygons(camera, pose, disks);
  ASSERT_TRUE(img.IsUsable()) << img.message;
  ASSERT_TRUE(WriteImage((dir / "grid.png").string(), img.image).IsUsable());
  WriteFile((dir / "target.json").string(), R"({"type": "circles-asymmetric", "rows": 5, "cols": 4, "spacing": 15, "radius": 5})");
  const CliResult r = RunCli("detect " + (dir / "grid.png").string() + " --target " + (dir / "target.json").string() +
                             " --out " + (dir / "obs.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json obs = json::parse(ReadFile((dir / "obs.json").string()));
  ASSERT_EQ(obs["views"][0]["points"].size(), 20u);
  for (int k = 0; k < 20; ++k) {
    const json& p = obs["views"][0]["points"][k];
    Eigen::Vector2d truth;
    camera.Project(pose * target.Centre(k), &truth);
    EXPECT_NEAR(p["object"][0].get<double>(), target.Centre(k).x(), 1e-12);
    EXPECT_LT((Eigen::Vector2d(p["image"][0], p["image"][1]) - truth).norm(), 0.2) << k;
  }
  WriteFile((dir / "bad.json").string(), R"({"type": "circles-asymmetric", "rows": 5, "cols": 4, "spacing": 15, "radius": 5, "x": 1})");
  const CliResult bad = RunCli("detect " + (dir / "grid.png").string() + " --target " + (dir / "bad.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown key 'x' in a circles-asymmetric target"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand
