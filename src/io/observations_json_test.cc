#include "eyeinhand/io/observations_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "eyeinhand/io/json_util.h"
#include "eyeinhand/util/error.h"
#include "io_test_util.h"

namespace eyeinhand {
namespace {

using json = nlohmann::json;
using testing::CameraError;
using testing::ErrorOf;

// The error of parsing `text` as OBS.json named "obs.json" (or as a camera named "cam.json").
// The file reader, which streams the point arrays, must say the same of the same text as a file.
std::string ObsError(const std::string& text) {
  const std::string error =
      ErrorOf([&] { ObservationsFromJson(JsonField(ParseJsonText(text, "obs.json"), "obs.json")); });
  const std::string path =
      (std::filesystem::temp_directory_path() / ("eyeinhand_obs_" + std::to_string(::getpid()) + ".json")).string();
  std::ofstream(path) << text;
  std::string streamed = ErrorOf([&] { ReadObservations(path); });
  std::filesystem::remove(path);
  if (streamed.rfind(path, 0) == 0) streamed = "obs.json" + streamed.substr(path.size());
  EXPECT_EQ(streamed, error) << text.substr(0, 300);
  return error;
}

// A valid OBS with `num_views` views of `num_points` points (non-coplanar), as JSON.
json ValidObs(int num_views = 2, int num_points = 8) {
  json views = json::array();
  for (int v = 0; v < num_views; ++v) {
    json points = json::array();
    for (int k = 0; k < num_points; ++k) {
      points.push_back({{"object", {k % 3, k / 3, 0.5 * (k % 2)}}, {"image", {10.0 + k, 20.0 + v}}});
    }
    views.push_back({{"name", "v" + std::to_string(v)}, {"points", points}});
  }
  return {{"image_size", {256, 200}}, {"views", views}};
}

TEST(JsonUtil, LineAndColumn) {
  int line = 0, column = 0;
  LineAndColumn("ab\ncd\nef", 4, &line, &column);
  EXPECT_EQ(line, 2);
  EXPECT_EQ(column, 2);
  LineAndColumn("ab", 0, &line, &column);
  EXPECT_EQ(line, 1);
  EXPECT_EQ(column, 1);
}

TEST(JsonUtil, MalformedJsonNamesLineAndColumn) {
  try {
    ParseJsonText("{\"a\":\n  [1, 2,, 3]}", "f.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    // The second ',' of line 2 is at column 9.
    EXPECT_EQ(what.rfind("f.json: malformed JSON at line 2, column 9: ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  EXPECT_THROW(ParseJsonText("", "f.json"), InputError);
  EXPECT_THROW(ParseJsonText("{\"a\": 1", "f.json"), InputError);
  EXPECT_THROW(ParseJsonText("{\"a\": 1} extra", "f.json"), InputError);
  EXPECT_THROW(ParseJsonText("[NaN]", "f.json"), InputError);
  EXPECT_THROW(ParseJsonText("[Infinity]", "f.json"), InputError);
}

TEST(JsonUtil, OverflowingNumberNamesTheField) {
  try {
    ParseJsonText("{\"a\": {\"b\": [1, 2, -1e400]}}", "f.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.json: field 'a.b[2]': number -1e400 is out of range (not finite)");
  }
  // Underflow to 0 is harmless and accepted.
  EXPECT_EQ(ParseJsonText("[1e-400]", "f.json")[0].get<double>(), 0.0);
}

TEST(JsonUtil, DuplicateKeyNamesTheField) {
  try {
    ParseJsonText("{\"views\": [{\"name\": \"a\", \"name\": \"b\"}]}", "f.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.json: field 'views[0].name': duplicate key");
  }
}

TEST(JsonUtil, ParsesLikeNlohmann) {
  const std::string text = R"({"x": [1, -2.5, 3e2, {"y": null, "z": [true, false, "s"]}], "w": {}})";
  EXPECT_EQ(ParseJsonText(text, "f.json"), json::parse(text));
}

TEST(JsonUtil, CannotOpen) {
  try {
    ReadJsonFile("/nonexistent/dir/obs.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/dir/obs.json: cannot open", 0), 0u) << e.what();
  }
  try {
    ReadJsonFile("/tmp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/tmp: cannot open (is a directory)");
  }
}

TEST(JsonUtil, TypedAccessNamesThePath) {
  const json j = json::parse(R"({"a": [{"p": [1, "x"]}, {"q": 1.5, "s": "t", "n": 3.0}]})");
  const JsonField root(j, "f.json");
  auto message = [](auto&& f) { return ErrorOf(f); };
  EXPECT_EQ(message([&] { root["a"][0]["p"].Vector<2>(); }),
            "f.json: field 'a[0].p': expected 2 finite numbers (element 1 is string)");
  EXPECT_EQ(message([&] { root["a"][0]["p"].Vector<3>(); }),
            "f.json: field 'a[0].p': expected 3 finite numbers, got 2 elements");
  EXPECT_EQ(message([&] { root["a"][1]["missing"]; }), "f.json: field 'a[1]': missing 'missing'");
  EXPECT_EQ(message([&] { root["a"][2]; }), "f.json: field 'a': expected at least 3 elements, got 2");
  EXPECT_EQ(message([&] { root["a"][1]["q"].Int(); }), "f.json: field 'a[1].q': expected an integer, got 1.5");
  EXPECT_EQ(root["a"][1]["n"].Int(), 3);
  EXPECT_EQ(message([&] { root["a"][1]["s"].Number(); }), "f.json: field 'a[1].s': expected a finite number");
  EXPECT_EQ(message([&] { root["a"][1]["q"].String(); }), "f.json: field 'a[1].q': expected a string");
  EXPECT_EQ(message([&] { root["missing"]; }), "f.json: top level: missing 'missing'");
  EXPECT_EQ(message([&] { root["a"]["x"]; }), "f.json: field 'a': expected an object");
  EXPECT_EQ(root["a"][1]["q"].Number(), 1.5);
  EXPECT_FALSE(root["a"][1].Find("zz").has_value());
}

TEST(JsonUtil, MatrixNestedOrFlat) {
  const json nested = json::parse("[[1, 2, 3], [4, 5, 6]]");
  const json flat = json::parse("[1, 2, 3, 4, 5, 6]");
  Eigen::MatrixXd expected(2, 3);
  expected << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(JsonField(nested, "f").Matrix(2, 3), expected);
  EXPECT_EQ(JsonField(flat, "f").Matrix(2, 3), expected);
  EXPECT_THROW(JsonField(flat, "f").Matrix(3, 3), InputError);
  EXPECT_EQ(JsonField(JsonMatrix(expected), "f").Matrix(2, 3), expected);
}

TEST(ObservationsJson, ReadsValidFileAndRoundTrips) {
  const json j = ValidObs(2, 8);
  const Observations obs = ObservationsFromJson(JsonField(j, "obs.json"));
  EXPECT_EQ(obs.width, 256);
  EXPECT_EQ(obs.height, 200);
  ASSERT_EQ(obs.views.size(), 2u);
  EXPECT_EQ(obs.views[1].name, "v1");
  ASSERT_EQ(obs.views[1].points.size(), 8u);
  EXPECT_EQ(obs.views[1].points[4].object, Eigen::Vector3d(1, 1, 0));
  EXPECT_EQ(obs.views[1].points[4].image, Eigen::Vector2d(14, 21));
  EXPECT_EQ(obs.NumPoints(), 16);
  EXPECT_EQ(ObservationsToJson(obs), j);
}

TEST(ObservationsJson, ReadsFromFile) {
  const auto path = std::filesystem::temp_directory_path() / "eyeinhand_io_test_obs.json";
  std::ofstream(path) << ValidObs(1, 6).dump();
  EXPECT_EQ(ReadObservations(path.string()).views[0].points.size(), 6u);
  std::filesystem::remove(path);
}

TEST(ObservationsJson, FileReaderStreamsThePointsInAnyKeyOrder) {
  // image_size written after the views: the streamed points are checked against it at the end.
  json j = ValidObs(3, 200);
  j["views"][1]["points"][7]["image_cov"] = {0.04, 0.01, 0.09};
  std::string text = j.dump();
  const std::string size = R"("image_size":[256,200],)";
  ASSERT_EQ(text.find(size), 1u);
  text = "{" + text.substr(1 + size.size(), text.size() - 2 - size.size()) + "," + size.substr(0, size.size() - 1) + "}";
  ASSERT_EQ(json::parse(text), j);
  const auto path = std::filesystem::temp_directory_path() / ("eyeinhand_obs_order_" + std::to_string(::getpid()) + ".json");
  std::ofstream(path) << text;
  const Observations streamed = ReadObservations(path.string());
  const Observations document = ObservationsFromJson(JsonField(j, "obs.json"));
  EXPECT_EQ(ObservationsToJson(streamed), ObservationsToJson(document));
  EXPECT_EQ(streamed.views[1].points[7].image_cov, document.views[1].points[7].image_cov);
  EXPECT_EQ(streamed.views[2].points.capacity(), 200u);  // each view's vector trimmed
  // A point outside the image given before the image size is still named.
  j["views"][2]["points"][199]["image"] = {300, 10};
  text = j.dump();
  text = "{" + text.substr(1 + size.size(), text.size() - 2 - size.size()) + "," + size.substr(0, size.size() - 1) + "}";
  std::ofstream(path) << text;
  EXPECT_EQ(ErrorOf([&] { ReadObservations(path.string()); }),
            path.string() + ": field 'views[2].points[199].image': (300, 10) is outside the 256x200 image "
                            "(accepted: -1 <= u <= 256, -1 <= v <= 200)");
  std::filesystem::remove(path);
}

TEST(ObservationsJson, DefaultViewNames) {
  json j = ValidObs(3, 6);
  for (auto& v : j["views"]) v.erase("name");
  const Observations obs = ObservationsFromJson(JsonField(j, "obs.json"));
  EXPECT_EQ(obs.views[0].name, "view0");
  EXPECT_EQ(obs.views[2].name, "view2");
}

TEST(ObservationsJson, DifferentCountsPerViewAreAccepted) {
  json j = ValidObs(2, 8);
  j["views"][1]["points"].erase(7);
  EXPECT_EQ(ObsError(j.dump()), "");
}

TEST(ObservationsJson, BadInputMessages) {
  auto with = [](auto edit) {
    json j = ValidObs(3, 8);
    edit(j);
    return ObsError(j.dump());
  };
  EXPECT_EQ(ObsError("[1, 2]"), "obs.json: top level: expected an object");
  EXPECT_EQ(with([](json& j) { j.erase("image_size"); }), "obs.json: top level: missing 'image_size'");
  EXPECT_EQ(with([](json& j) { j.erase("views"); }), "obs.json: top level: missing 'views'");
  EXPECT_EQ(with([](json& j) { j["views"][1].erase("points"); }),
            "obs.json: field 'views[1]': missing 'points'");
  EXPECT_EQ(with([](json& j) { j["views"][2]["points"][3].erase("object"); }),
            "obs.json: field 'views[2].points[3]': missing 'object'");
  EXPECT_EQ(with([](json& j) { j["views"][0]["points"][7].erase("image"); }),
            "obs.json: field 'views[0].points[7]': missing 'image'");
  // Wrong types.
  EXPECT_EQ(with([](json& j) { j["views"] = json::object(); }), "obs.json: field 'views': expected an array");
  EXPECT_EQ(with([](json& j) { j["views"][1] = 5; }), "obs.json: field 'views[1]': expected an object");
  EXPECT_EQ(with([](json& j) { j["views"][1]["points"] = "many"; }),
            "obs.json: field 'views[1].points': expected an array");
  EXPECT_EQ(with([](json& j) { j["views"][1]["points"][2] = json::array({1, 2}); }),
            "obs.json: field 'views[1].points[2]': expected an object");
  EXPECT_EQ(with([](json& j) { j["views"][2]["points"][7]["image"] = {1.0, "2"}; }),
            "obs.json: field 'views[2].points[7].image': expected 2 finite numbers (element 1 is string)");
  EXPECT_EQ(with([](json& j) { j["views"][2]["points"][7]["image"] = {1.0, nullptr}; }),
            "obs.json: field 'views[2].points[7].image': expected 2 finite numbers (element 1 is null)");
  EXPECT_EQ(with([](json& j) { j["views"][2]["points"][7]["image"] = {1.0, true}; }),
            "obs.json: field 'views[2].points[7].image': expected 2 finite numbers (element 1 is boolean)");
  EXPECT_EQ(with([](json& j) { j["views"][0]["points"][1]["object"] = {1.0, 2.0}; }),
            "obs.json: field 'views[0].points[1].object': expected 3 finite numbers, got 2 elements");
  EXPECT_EQ(with([](json& j) { j["views"][0]["name"] = 3; }), "obs.json: field 'views[0].name': expected a string");
  EXPECT_EQ(with([](json& j) { j["views"][0]["name"] = ""; }),
            "obs.json: field 'views[0].name': expected a non-empty string");
  // image_size.
  for (const json& bad : {json({0, 256}), json({256, -1}), json({256}), json({256.5, 100}), json("256x256"),
                          json({256, 100, 1}), json({"256", 100})}) {
    EXPECT_EQ(with([&](json& j) { j["image_size"] = bad; }),
              "obs.json: field 'image_size': expected 2 positive integers [width, height]")
        << bad.dump();
  }
  // Empty views and too few points.
  EXPECT_EQ(with([](json& j) { j["views"] = json::array(); }),
            "obs.json: field 'views': no views (expected at least one)");
  EXPECT_EQ(with([](json& j) {
              auto& p = j["views"][1]["points"];
              p.erase(p.begin() + 5, p.end());
            }),
            "obs.json: field 'views[1].points': view 'v1' has 5 points, at least 6 are needed");
  EXPECT_EQ(with([](json& j) { j["views"][2]["points"] = json::array(); }),
            "obs.json: field 'views[2].points': view 'v2' has 0 points, at least 6 are needed");
  // Duplicate names, including a given name equal to a default one.
  EXPECT_EQ(with([](json& j) { j["views"][2]["name"] = "v0"; }),
            "obs.json: field 'views[2].name': duplicate view name 'v0' (also views[0])");
  EXPECT_EQ(with([](json& j) {
              j["views"][0]["name"] = "view1";
              j["views"][1].erase("name");
            }),
            "obs.json: field 'views[1]': duplicate view name 'view1' (also views[0])");
  // Outside the image (256 x 200, margin 1 px).
  EXPECT_EQ(with([](json& j) { j["views"][1]["points"][3]["image"] = {300.5, 12}; }),
            "obs.json: field 'views[1].points[3].image': (300.5, 12) is outside the 256x200 image "
            "(accepted: -1 <= u <= 256, -1 <= v <= 200)");
  EXPECT_NE(with([](json& j) { j["views"][1]["points"][3]["image"] = {10, -1.5}; }), "");
  EXPECT_NE(with([](json& j) { j["views"][1]["points"][3]["image"] = {10, 200.01}; }), "");
  EXPECT_EQ(with([](json& j) { j["views"][1]["points"][3]["image"] = {-1, 200}; }), "");
  EXPECT_EQ(with([](json& j) { j["views"][1]["points"][3]["image"] = {256, -0.5}; }), "");
}

TEST(ObservationsJson, NonFiniteNumbersAreRejectedWithTheirField) {
  json j = ValidObs(2, 8);
  j["views"][1]["points"][2]["object"][2] = 987654.25;
  const std::string text = j.dump();
  for (const char* literal : {"1e400", "-1e400", "1.7976931348623159e308"}) {
    std::string bad = text;
    bad.replace(bad.find("987654.25"), 9, literal);
    EXPECT_EQ(ObsError(bad), std::string("obs.json: field 'views[1].points[2].object[2]': number ") +
                                 literal + " is out of range (not finite)");
  }
  // NaN / Infinity literals are not JSON.
  for (const char* literal : {"NaN", "Infinity", "-Infinity", "nan", "inf"}) {
    std::string bad = text;
    bad.replace(bad.find("987654.25"), 9, literal);
    EXPECT_EQ(ObsError(bad).rfind("obs.json: malformed JSON at line 1, column ", 0), 0u) << literal;
  }
  // A number given as a string.
  std::string bad = text;
  bad.replace(bad.find("987654.25"), 9, "\"1.5\"");
  EXPECT_EQ(ObsError(bad), "obs.json: field 'views[1].points[2].object': expected 3 finite numbers (element 2 is string)");
}

TEST(CameraJson, RoundTripBothModels) {
  const Camera rr = Camera::Rr0994(1500.5, 1501.25, 128.5, 127.75, -2.5e-7, 256, 256);
  const Camera cv = Camera::OpenCv({.fx = 832.5, .fy = 832.53, .cx = 303.959, .cy = 206.585,
                                    .k1 = -0.228601, .k2 = 0.190353, .p1 = 1e-4, .p2 = -2e-4,
                                    .k3 = 0.01, .width = 640, .height = 480});
  for (const Camera& c : {rr, cv}) {
    const json j = CameraToJson(c);
    const Camera back = CameraFromJson(JsonField(j, "cam.json"));
    EXPECT_EQ(back.model(), c.model());
    EXPECT_EQ(back.width(), c.width());
    EXPECT_EQ(back.height(), c.height());
    EXPECT_EQ(back.params(), c.params());  // 17 significant digits: exact
    EXPECT_EQ(ParseJsonText(j.dump(), "x"), j);
  }
  EXPECT_EQ(CameraToJson(rr)["kd"].get<double>(), -2.5e-7);
  EXPECT_EQ(CameraToJson(cv)["k2"].get<double>(), 0.190353);
}

TEST(CameraJson, MissingDistortionIsZero) {
  const Camera c = CameraFromJson(
      JsonField(json::parse(R"({"model": "opencv", "fx": 800, "fy": 800, "cx": 320, "cy": 240,
                                "k1": -0.1, "image_size": [640, 480]})"),
                "cam.json"));
  EXPECT_EQ(c.params(), (std::vector<double>{800, 800, 320, 240, -0.1, 0, 0, 0, 0, 0}));
}

TEST(CameraJson, BadInput) {
  EXPECT_EQ(CameraError(R"({"model": "pinhole", "fx": 1})"),
            "cam.json: field 'model': unknown camera model 'pinhole' (expected one of rr0994, opencv, "
            "opencv-rational, fisheye, double-sphere, eucm)");
  EXPECT_EQ(CameraError(R"({"model": "rr0994", "fx": 1, "fy": 1, "cx": 1, "cy": 1})"),
            "cam.json: top level: missing 'image_size'");
  EXPECT_EQ(CameraError(R"({"model": "rr0994", "fx": 1, "fy": 1, "cx": 1, "image_size": [2, 2]})"),
            "cam.json: top level: missing 'cy'");
  EXPECT_EQ(CameraError(R"({"model": "rr0994", "fx": 1, "fy": 1, "cx": 1, "cy": 1, "k1": 0, "image_size": [2, 2]})"),
            "cam.json: field 'k1': not a parameter of model rr0994 (its parameters: fx, fy, cx, cy, kd)");
  EXPECT_EQ(CameraError(R"({"model": "opencv", "fx": 1, "fy": 1, "cx": 1, "cy": 1, "kd": 0, "image_size": [2, 2]})"),
            "cam.json: field 'kd': not a parameter of model opencv (its parameters: fx, fy, cx, cy, k1, k2, p1, p2, k3, skew)");
  EXPECT_EQ(CameraError(R"({"model": "rr0994", "fx": "1", "fy": 1, "cx": 1, "cy": 1, "image_size": [2, 2]})"),
            "cam.json: field 'fx': expected a finite number");
  const std::string neg = CameraError(R"({"model": "rr0994", "fx": -1, "fy": 1, "cx": 1, "cy": 1, "image_size": [2, 2]})");
  EXPECT_EQ(neg.rfind("cam.json: top level: invalid camera: ", 0), 0u) << neg;
}

TEST(CameraJson, ReadCameraAcceptsResultFile) {
  const Camera rr = Camera::Rr0994(1500, 1500, 128, 128, 1e-7, 256, 256);
  const auto dir = std::filesystem::temp_directory_path();
  const auto cam_path = dir / "eyeinhand_io_test_cam.json";
  const auto result_path = dir / "eyeinhand_io_test_result.json";
  std::ofstream(cam_path) << CameraToJson(rr).dump();
  std::ofstream(result_path) << json({{"camera", CameraToJson(rr)}, {"rms_px", 0.1}}).dump();
  EXPECT_EQ(ReadCamera(cam_path.string()).params(), rr.params());
  EXPECT_EQ(ReadCamera(result_path.string()).params(), rr.params());
  std::filesystem::remove(cam_path);
  std::filesystem::remove(result_path);
}

TEST(PoseJson, RoundTripRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    const double angle = (trial % 10 == 0) ? std::numbers::pi - 1e-3 * (u(rng) + 1.0) : 3.0 * std::abs(u(rng));
    const Rigid3 pose = Rigid3::FromRotationVector(angle * axis, Eigen::Vector3d(100 * u(rng), 100 * u(rng), 500 + 100 * u(rng)));
    const json j = ParseJsonText(PoseToJson(pose).dump(), "pose.json");
    const Rigid3 back = PoseFromJson(JsonField(j, "pose.json"));
    EXPECT_LT(RotationDistance(back, pose), 1e-12);
    EXPECT_LT(TranslationDistance(back, pose), 1e-12);
    // From the matrix alone.
    json m_only = {{"cam_from_object", j["cam_from_object"]}};
    const Rigid3 back_m = PoseFromJson(JsonField(m_only, "pose.json"));
    EXPECT_LT(RotationDistance(back_m, pose), 1e-12);
    EXPECT_LT(TranslationDistance(back_m, pose), 1e-12);
  }
}

TEST(PoseJson, BadInput) {
  auto err = [](const std::string& text) {
    return ErrorOf([&] { PoseFromJson(JsonField(json::parse(text), "pose.json")); });
  };
  EXPECT_EQ(err(R"({"rotation_vector_deg": [1, 2, 3]})"), "pose.json: top level: missing 'translation'");
  EXPECT_EQ(err(R"({})"), "pose.json: top level: missing 'rotation_vector_deg' and 'translation' (or 'cam_from_object')");
  EXPECT_EQ(err(R"({"cam_from_object": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})"),
            "pose.json: field 'cam_from_object': the rotation block is not orthonormal with determinant +1 (to 1e-4)");
  EXPECT_EQ(err(R"({"cam_from_object": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]})"),
            "pose.json: field 'cam_from_object': the last row of a 4x4 rigid transform must be 0 0 0 1");
}

TEST(ObservationsJson, DescribePointBehindCamera) {
  View view{"v", {}};
  for (int i = 0; i < 6; ++i) view.points.push_back({Eigen::Vector3d(i, 0, 10.0 - 3.0 * i), Eigen::Vector2d::Zero()});
  EXPECT_EQ(DescribePointBehindCamera(view, Rigid3()), "point 4 (of 6) is behind the camera (z = -2)");
  EXPECT_EQ(DescribePointBehindCamera(view, Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 6))), "");
}

TEST(ResultJson, CalibrationResultHasTheDocumentedFields) {
  CalibrationResult r;
  r.status = Status::kOk;
  r.message = "converged";
  r.camera = Camera::Rr0994(1500, 1500, 128, 128, 0, 256, 256);
  r.stddev = {1, 2, 3, 4, 0};
  ViewCalibration v;
  v.name = "grid";
  v.cam_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 500));
  v.pose_stddev << std::numbers::pi / 180, 0, 0, 0.5, 0, 0;
  v.num_points = 240;
  v.rms_px = 0.3;
  r.views = {v};
  r.num_points = 240;
  r.dof = 469;
  CalibrationOptions options;
  options.fixed["kd"] = std::nullopt;
  const json j = CalibrationResultToJson(r, options);
  for (const char* key : {"camera", "stddev", "views", "rms_px", "max_px", "c2", "sigma_px", "dof",
                          "iterations", "status", "message", "fixed", "linear_only", "equal_focal"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"model", "fx", "fy", "cx", "cy", "kd", "image_size"}) EXPECT_TRUE(j["camera"].contains(key)) << key;
  for (const char* key : {"fx", "fy", "cx", "cy", "kd"}) EXPECT_TRUE(j["stddev"].contains(key)) << key;
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["fixed"]["kd"], 0.0);
  EXPECT_EQ(j["views"][0]["name"], "grid");
  EXPECT_NEAR(j["views"][0]["stddev"]["rotation_vector_deg"][0].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["views"][0]["stddev"]["translation"][0], 0.5);
  const Rigid3 back = PoseFromJson(JsonField(j["views"][0], "r.json"));
  EXPECT_LT(RotationDistance(back, v.cam_from_object), 1e-12);
  EXPECT_EQ(CameraFromJson(JsonField(j["camera"], "r.json")).params(), r.camera.params());
}

TEST(ResultJson, PoseResultSingleViewHasTopLevelPose) {
  View view{"only", std::vector<PointObservation>(6)};
  PoseResult p;
  p.status = Status::kOk;
  p.cam_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(5, 6, 700));
  const std::vector<View> views = {view};
  const std::vector<PoseResult> poses = {p};
  const json j = PoseResultToJson(views, poses, PoseOptions{});
  const Rigid3 top = PoseFromJson(JsonField(j, "pose.json"));
  EXPECT_LT(RotationDistance(top, p.cam_from_object), 1e-12);
  EXPECT_EQ(j["views"][0]["cam_from_object"].size(), 4u);
  EXPECT_EQ(j["views"][0]["name"], "only");
  // Two views: no top-level pose.
  const std::vector<View> views2 = {view, View{"b", view.points}};
  const std::vector<PoseResult> poses2 = {p, p};
  const json j2 = PoseResultToJson(views2, poses2, PoseOptions{});
  EXPECT_FALSE(j2.contains("rotation_vector_deg"));
  EXPECT_EQ(j2["views"].size(), 2u);
}

}  // namespace
}  // namespace eyeinhand
