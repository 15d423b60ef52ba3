// detect with a chessboard TARGET.json: a rendered board written as 8-bit gray, 16-bit gray and
// colour PNG, to OBS.json and the JSON report; --draw writes an overlay beside, never over, inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "cli_runner.h"
#include "eyeinhand/image/draw.h"
#include "eyeinhand/image/image_io.h"
#include "eyeinhand/image/render.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;
using namespace e2e;
using json = nlohmann::json;

constexpr double kBlack = 0.1, kWhite = 0.85, kBlur = 0.8, kNoise = 1.0;

ChessboardRenderResult RenderBoard(int bit_depth) {
  const ChessboardTarget target{6, 9, 0.025};
  const Camera camera = Camera::OpenCv({.fx = 760, .fy = 760, .cx = 318.2, .cy = 241.6, .k1 = -0.1,
                                        .width = 640, .height = 480});
  const double d2r = std::numbers::pi / 180.0;
  const Eigen::Matrix3d R = Rigid3::FromRotationVector(Eigen::Vector3d(25 * d2r, -10 * d2r, 12 * d2r),
                                                       Eigen::Vector3d::Zero()).rotation;
  const Eigen::Vector3d centre(4 * 0.025, 2.5 * 0.025, 0);
  RenderOptions o;
  o.background = kWhite;
  o.disk = kBlack;
  o.blur_sigma_px = kBlur;
  o.noise_sigma = kNoise * (bit_depth == 16 ? 257.0 : 1.0);
  o.bit_depth = bit_depth;
  o.seed = 5;
  return RenderChessboard(camera, Rigid3(R, Eigen::Vector3d(0, 0, 0.42) - R * centre), target, o);
}

// Every point of OBS.json sits at the true projection of its labelled corner.
void ExpectObservationsAtTruth(const json& obs, const ChessboardRenderResult& truth, const std::string& what) {
  ASSERT_EQ(obs["views"].size(), 1u) << what;
  const json& pts = obs["views"][0]["points"];
  ASSERT_EQ(pts.size(), 54u) << what;
  for (const json& p : pts) {
    const int col = static_cast<int>(std::lround(p["object"][0].get<double>() / 0.025));
    const int row = static_cast<int>(std::lround(p["object"][1].get<double>() / 0.025));
    ASSERT_TRUE(row >= 0 && row < 6 && col >= 0 && col < 9) << what;
    const Eigen::Vector2d im(p["image"][0], p["image"][1]);
    // Noise 1 grey level on a 190-level step, blur 0.8 px: a few hundredths of a pixel; 0.1 px is
    // far below a wrong label (a square, ~25 px) and above the model's floor.
    EXPECT_LT((im - truth.corners[row * 9 + col].px).norm(), 0.1) << what << " (" << row << "," << col << ")";
    ASSERT_TRUE(p.contains("image_cov")) << what;
    EXPECT_GT(p["image_cov"][0].get<double>(), 0.0) << what;
  }
}

TEST(ChessboardE2e, GrayColourAnd16BitImagesToObservationsAndReport) {
  const fs::path dir = TempDir("chessboard");
  WriteFile((dir / "target.json").string(), R"({"type": "chessboard", "rows": 6, "cols": 9, "square": 0.025, "units": "m"})");
  const ChessboardRenderResult gray8 = RenderBoard(8), gray16 = RenderBoard(16);
  ASSERT_TRUE(gray8.IsUsable() && gray16.IsUsable());
  ASSERT_TRUE(WriteImage((dir / "gray8.png").string(), gray8.image).IsUsable());
  ASSERT_TRUE(WriteImage((dir / "gray16.png").string(), gray16.image).IsUsable());
  // Colour: the board printed on a warm tint; BT.601 luma of (g, 0.9 g, 0.7 g) is 0.907 g.
  RgbImage colour = ToRgb(gray8.image);
  for (size_t k = 0; k < colour.rgb.size(); k += 3) {
    colour.rgb[k + 1] = static_cast<uint8_t>(std::lround(0.9 * colour.rgb[k + 1]));
    colour.rgb[k + 2] = static_cast<uint8_t>(std::lround(0.7 * colour.rgb[k + 2]));
  }
  const RgbEncodeResult png = EncodeRgbPng(colour);
  ASSERT_TRUE(png.IsUsable()) << png.message;
  WriteFile((dir / "colour.png").string(), png.bytes);

  struct Case {
    const char* file;
    const ChessboardRenderResult* truth;
    double contrast;  // black-to-white step in the file's grey levels
  };
  const Case cases[] = {{"gray8.png", &gray8, (kWhite - kBlack) * 255},
                        {"gray16.png", &gray16, (kWhite - kBlack) * 65535},
                        {"colour.png", &gray8, (kWhite - kBlack) * 255 * 0.907}};
  for (const Case& c : cases) {
    const std::string img = (dir / c.file).string(), out = (dir / (std::string(c.file) + ".obs.json")).string();
    const CliResult r = RunCli("detect " + img + " --target " + (dir / "target.json").string() +
                               " --format json --quiet --out " + out + " --draw " + (dir / "draw").string());
    ASSERT_EQ(r.exit_code, 0) << c.file << ": " << r.err;
    const json rep = json::parse(r.out);
    const json& im = rep["images"][0];
    EXPECT_EQ(im["status"], "ok") << c.file;
    EXPECT_EQ(im["type"], "chessboard") << c.file;
    EXPECT_EQ(im["found"].get<int>(), 54) << c.file;
    EXPECT_EQ(im["expected"].get<int>(), 54) << c.file;
    EXPECT_FALSE(im["partial"].get<bool>()) << c.file;
    EXPECT_FALSE(im["ambiguous"].get<bool>()) << c.file;  // rows + cols odd
    EXPECT_EQ(im["grid"]["rows"].get<int>(), 6) << c.file;
    EXPECT_EQ(im["grid"]["cols"].get<int>(), 9) << c.file;
    const json& q = im["quality"];
    EXPECT_EQ(q["unrefined"].get<int>(), 0) << c.file;
    // The fitted step and blur are those rendered: contrast within 3 % (noise and the gain of the
    // 8-bit rounding), edge blur within 0.15 px of the renderer's sd.
    EXPECT_NEAR(q["median_contrast"].get<double>(), c.contrast, 0.03 * c.contrast) << c.file;
    EXPECT_NEAR(q["median_edge_width_px"].get<double>(), kBlur, 0.15) << c.file;
    EXPECT_GT(q["median_sd_px"].get<double>(), 0.0) << c.file;
    EXPECT_LE(q["median_sd_px"].get<double>(), q["max_sd_px"].get<double>()) << c.file;
    EXPECT_LT(q["max_sd_px"].get<double>(), 0.1) << c.file;
    ExpectObservationsAtTruth(json::parse(ReadFile(out)), *c.truth, c.file);
    // The overlay: same size as the input, marks drawn at the corners (pixels changed there).
    const fs::path drawn = dir / "draw" / (fs::path(c.file).stem().string() + "_detect.png");
    ASSERT_TRUE(fs::exists(drawn)) << drawn;
    const ImageReadResult over = ReadImage(drawn.string());
    ASSERT_TRUE(over.IsUsable()) << over.message;
    EXPECT_EQ(over.image.width, 640);
    EXPECT_EQ(over.image.height, 480);
    const ImageReadResult in = ReadImage(img);
    ASSERT_TRUE(in.IsUsable());
    int changed = 0;
    for (const auto& t : c.truth->corners) {
      const int x = static_cast<int>(std::lround(t.px.x())), y = static_cast<int>(std::lround(t.px.y()));
      changed += std::abs(over.image(x, y) * 255.0 / over.image.max_value - in.image(x, y) * 255.0 / in.image.max_value) > 8;
    }
    EXPECT_GT(changed, 40) << c.file;
  }
  // --draw into the input's own directory would overwrite nothing: the overlay has its own name,
  // and the input is unchanged.
  const std::string before = ReadFile((dir / "gray8.png").string());
  const CliResult again = RunCli("detect " + (dir / "gray8.png").string() + " --target " + (dir / "target.json").string() +
                                 " --quiet --out " + (dir / "again.json").string() + " --draw " + dir.string());
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(ReadFile((dir / "gray8.png").string()), before);
  EXPECT_TRUE(fs::exists(dir / "gray8_detect.png"));
  fs::remove_all(dir);
}

// A board with the wrong size in TARGET.json and an image without a board: the report gives the
// reason, exit 3, no OBS.json.
TEST(ChessboardE2e, ReasonsWhenNoBoardIsFound) {
  const fs::path dir = TempDir("chessboard_none");
  WriteFile((dir / "target.json").string(), R"({"type": "chessboard", "rows": 5, "cols": 7, "square": 0.025})");
  const ChessboardRenderResult board = RenderBoard(8);
  ASSERT_TRUE(WriteImage((dir / "board.png").string(), board.image).IsUsable());
  ASSERT_TRUE(WriteImage((dir / "blank.png").string(), GrayImage(640, 480, 255, 180)).IsUsable());
  const CliResult r = RunCli("detect " + (dir / "board.png").string() + " " + (dir / "blank.png").string() +
                             " --target " + (dir / "target.json").string() + " --format json --quiet --out " +
                             (dir / "obs.json").string());
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(fs::exists(dir / "obs.json"));
  EXPECT_NE(r.err.find("board.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wrong rows/cols"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("blank.png"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace eyeinhand
