// Strict schemas and input limits of every JSON reader: unknown keys (with the nearest known key),
// duplicate keys, NUL bytes, nesting depth, file size and streams without end, and that every file
// the tool writes is read back by the reader of its kind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/image_json.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/error.h"
#include "io_test_util.h"

namespace eyeinhand {
namespace {

using json = nlohmann::json;
using testing::CameraError;
using testing::ErrorOf;

TEST(StrictSchema, UnknownCameraKeyNamesTheNearestKnownOne) {
  const std::string base = R"("model": "opencv", "fx": 400, "fy": 400, "cx": 320, "cy": 240, "image_size": [640, 480])";
  // A misspelt distortion coefficient was read as zero distortion before: now an error.
  EXPECT_EQ(CameraError("{" + base + R"(, "K1": -0.2})"),
            "cam.json: top level: unknown key 'K1' in camera (did you mean 'k1'?)");
  EXPECT_EQ(CameraError("{" + base + R"(, "k_2": 0.05})"),
            "cam.json: top level: unknown key 'k_2' in camera (did you mean 'k2'?)");
  // Nothing close: no suggestion.
  EXPECT_EQ(CameraError("{" + base + R"(, "serial": "A1"})"), "cam.json: top level: unknown key 'serial' in camera");
  EXPECT_EQ(CameraError("{" + base + R"(, "k1": -0.2})"), "");
}

TEST(StrictSchema, AParameterOfAnotherModelIsNamedAsSuch) {
  // "xi" is a double-sphere parameter: in an eucm camera it is refused, with the model's own list.
  const std::string eucm = R"("model": "eucm", "fx": 460, "fy": 459, "cx": 365, "cy": 249, "alpha": 0.63,
                              "beta": 1.05, "image_size": [752, 480])";
  EXPECT_EQ(CameraError("{" + eucm + "}"), "");
  const std::string e = CameraError("{" + eucm + R"(, "xi": 0.1})");
  EXPECT_NE(e.find("'xi'"), std::string::npos) << e;
  EXPECT_NE(e.find("not a parameter of model eucm"), std::string::npos) << e;
  EXPECT_NE(e.find("alpha, beta"), std::string::npos) << e;
}

TEST(StrictSchema, UnknownKeysInEveryReader) {
  auto parse = [](const std::string& text) { return ParseJsonText(text, "f.json"); };
  const json obs = parse(R"({"image_size": [100, 100], "views": [{"name": "a", "points": [
      {"object": [0,0,0], "image": [1,1]}, {"object": [1,0,0], "image": [2,1]}, {"object": [0,1,0], "image": [1,2]},
      {"object": [1,1,0], "image": [2,2]}, {"object": [2,0,1], "image": [3,1]}, {"object": [0,2,1], "image": [1,3]}]}]})");
  ASSERT_EQ(ErrorOf([&] { ObservationsFromJson(JsonField(obs, "f.json")); }), "");
  json o = obs;
  o["view"] = 1;
  EXPECT_EQ(ErrorOf([&] { ObservationsFromJson(JsonField(o, "f.json")); }),
            "f.json: top level: unknown key 'view' in observations (did you mean 'views'?)");
  o = obs;
  o["views"][0]["points"][3]["img"] = {1, 2};
  EXPECT_EQ(ErrorOf([&] { ObservationsFromJson(JsonField(o, "f.json")); }),
            "f.json: field 'views[0].points[3]': unknown key 'img' in a point");
  const json target = parse(R"({"rows": 6, "cols": 8, "pitch": 32, "radius": 8, "radiu": 8})");
  EXPECT_EQ(ErrorOf([&] { TargetFromJson(JsonField(target, "t.json")); }),
            "t.json: top level: unknown key 'radiu' in target (did you mean 'radius'?)");
  const json pose = parse(R"({"rotation_vector_deg": [0, 0, 0], "translation": [0, 0, 1], "translaton": [0, 0, 2]})");
  EXPECT_EQ(ErrorOf([&] { PoseFromJson(JsonField(pose, "p.json")); }),
            "p.json: top level: unknown key 'translaton' in pose (did you mean 'translation'?)");
  json robot = RobotToJson(*RobotModel::Preset("aid-v5"));
  ASSERT_EQ(ErrorOf([&] { RobotFromJson(JsonField(robot, "r.json")); }), "");
  robot["joints"][2]["zero_dg"] = 1.0;
  EXPECT_NE(ErrorOf([&] { RobotFromJson(JsonField(robot, "r.json")); })
                .find("field 'joints[2]': unknown key 'zero_dg' in a joint (did you mean 'zero_deg'?)"),
            std::string::npos);
  const json data = parse(R"({"poses": [{"base_from_wrist": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
      "cam_from_object": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "weight": 2}]})");
  EXPECT_EQ(ErrorOf([&] { HandEyeDataFromJson(JsonField(data, "d.json")); }),
            "d.json: field 'poses[0]': unknown key 'weight' in a pose");
}

TEST(StrictSchema, WrittenFilesAreReadBack) {
  // X.json as written by the tool (every field of HandEyeResultToJson) is accepted by the reader.
  HandEyeResult r;
  r.status = Status::kOk;
  r.has_covariance = true;
  json x = HandEyeResultToJson(r);
  x["data"] = "data.json";
  const auto dir = std::filesystem::temp_directory_path() / "eyeinhand_strict_schema_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "x.json").string();
  std::ofstream(path) << x.dump(1);
  EXPECT_EQ(ErrorOf([&] { ReadHandEyeFile(path); }), "");
  std::filesystem::remove_all(dir);
}

TEST(StrictSchema, DuplicateKeysAndNulBytes) {
  EXPECT_EQ(ErrorOf([&] { ParseJsonText(R"({"a": {"b": 1, "b": 2}})", "f.json"); }),
            "f.json: field 'a.b': duplicate key");
  // Bytes after a NUL were ignored before (the parser stopped there as at the end of the text).
  const std::string text = std::string("{\"a\": 1}\n") + '\0' + "{\"b\": 2}";
  EXPECT_EQ(ErrorOf([&] { ParseJsonText(text, "f.json"); }), "f.json: NUL byte at line 2, column 1");
}

TEST(StrictSchema, NestingDepthIsLimited) {
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_EQ(ErrorOf([&] { ParseJsonText(ok, "f.json"); }), "");
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_NE(ErrorOf([&] { ParseJsonText(deep, "f.json"); }).find("nested deeper than 64 levels"), std::string::npos);
}

TEST(StrictSchema, EndlessStreamIsCutAtTheSizeLimit) {
  // /dev/zero has no end: the reader stops at its first byte.
  EXPECT_EQ(ErrorOf([] { ReadJsonFile("/dev/zero"); }), "/dev/zero: NUL byte at line 1, column 1");
  // A pipe of endless white space: the reader stops at the limit, having read just past it.
  const std::string fifo = (std::filesystem::temp_directory_path() /
                            ("eyeinhand_endless_" + std::to_string(::getpid()) + ".json")).string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::signal(SIGPIPE, SIG_IGN);  // the writer sees EPIPE when the reader stops
  std::size_t written = 0;
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    const std::string spaces(1 << 16, ' ');
    for (ssize_t n; (n = ::write(fd, spaces.data(), spaces.size())) > 0;) written += static_cast<std::size_t>(n);
    ::close(fd);
  });
  EXPECT_EQ(ErrorOf([&] { ReadJsonFile(fifo); }), fifo + ": larger than the limit of 256 MiB");
  writer.join();
  std::filesystem::remove(fifo);
  EXPECT_GT(written, kMaxJsonFileBytes);
  EXPECT_LT(written, kMaxJsonFileBytes + (std::size_t{1} << 20));  // the pipe's buffer and one block
}

TEST(StrictSchema, TargetSizeLimits) {
  const json big = ParseJsonText(R"({"rows": 1000, "cols": 1000, "pitch": 32, "radius": 8})", "t.json");
  EXPECT_EQ(ErrorOf([&] { TargetFromJson(JsonField(big, "t.json")); }),
            "t.json: top level: rows x cols = 1000000 disks, more than the limit of 10000");
  const json ok = ParseJsonText(R"({"rows": 100, "cols": 100, "pitch": 32, "radius": 8})", "t.json");
  EXPECT_EQ(ErrorOf([&] { TargetFromJson(JsonField(ok, "t.json")); }), "");
}

TEST(StrictSchema, HandEyePoseCountLimit) {
  json data = {{"poses", json::array()}};
  const json eye = json::parse("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]");
  for (std::size_t i = 0; i <= kMaxHandEyePoses; ++i)
    data["poses"].push_back({{"name", "p" + std::to_string(i)}, {"base_from_wrist", eye}, {"cam_from_object", eye}});
  EXPECT_EQ(ErrorOf([&] { HandEyeDataFromJson(JsonField(data, "d.json")); }),
            "d.json: field 'poses': " + std::to_string(kMaxHandEyePoses + 1) + " poses, more than the limit of " + std::to_string(kMaxHandEyePoses));
}

TEST(StrictSchema, NearestKey) {
  EXPECT_EQ(NearestKey("K1", {"k1", "k2"}), "k1");
  EXPECT_EQ(NearestKey("image_sise", {"image_size", "views"}), "image_size");
  EXPECT_EQ(NearestKey("xyz", {"image_size", "views"}), "");
}

}  // namespace
}  // namespace eyeinhand
