#include "eyeinhand/io/handeye_json.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <random>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/io/pose_formats.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("eyeinhand_hej_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

// The error of the codec on `text` as "D.json". The file reader, which streams the poses, must say
// the same of the same text as a file (it then also estimates the poses given by points only).
std::string ErrorOf(const std::string& text) {
  std::string error;
  try {
    HandEyeDataFromJson(JsonField(ParseJsonText(text, "D.json"), "D.json"));
  } catch (const InputError& e) {
    error = e.what();
  }
  if (!error.empty()) {
    const std::string path = WriteTemp("D.json", text);
    std::string streamed;
    try {
      ReadHandEyeData(path);
    } catch (const InputError& e) {
      streamed = e.what();
    }
    fs::remove(path);
    if (streamed.rfind(path, 0) == 0) streamed = "D.json" + streamed.substr(path.size());
    EXPECT_EQ(streamed, error) << text.substr(0, 300);
  }
  return error;
}

const char* kIdentity = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";

TEST(HandEyeJson, ParsesMatricesAndNames) {
  const std::string text = std::string(R"({"poses": [{"name": "a", "base_from_wrist": )") + kIdentity +
                           R"(, "cam_from_object": [[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]},
                              {"base_from_wrist": )" + kIdentity + R"(, "cam_from_object": )" + kIdentity + "}]}";
  const HandEyeData d = HandEyeDataFromJson(JsonField(ParseJsonText(text, "D.json"), "D.json"));
  ASSERT_EQ(d.poses.size(), 2u);
  EXPECT_EQ(d.poses[0].name, "a");
  EXPECT_EQ(d.poses[1].name, "pose1");
  EXPECT_DOUBLE_EQ(d.poses[0].cam_from_object->translation.z(), 3.0);
}

TEST(HandEyeJson, ErrorsNameTheField) {
  EXPECT_EQ(ErrorOf(R"({"poses": []})"), "D.json: field 'poses': expected at least one pose");
  EXPECT_NE(ErrorOf(R"({"poses": [{"cam_from_object": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})")
                .find("field 'poses[0]': expected exactly one of 'base_from_wrist'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(R"({"poses": [{"base_from_wrist": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "cam_from_object": )") +
                    kIdentity + "}]}")
                .find("field 'poses[0].base_from_wrist': the rotation block is not orthonormal"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(R"({"poses": [{"joints": [0,0,0,0,0,0], "cam_from_object": )") + kIdentity + "}]}")
                .find("field 'poses[0].joints': joint values need a top-level 'robot'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(R"({"robot": "nope", "poses": [{"joints": [0,0,0,0,0,0], "cam_from_object": )") +
                    kIdentity + "}]}")
                .find("field 'robot': unknown robot 'nope'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(R"({"poses": [{"base_from_wrist": )") + kIdentity + "}]}")
                .find("expected 'cam_from_object' or 'points'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(R"({"poses": [{"base_from_wrist": )") + kIdentity +
                    R"(, "points": [{"object": [0,0,0], "image": [1,1]}]}]})")
                .find("field 'poses[0].points': image points need a top-level 'camera'"),
            std::string::npos);
}

TEST(HandEyeJson, FileReaderStreamsThePosesInAnyKeyOrder) {
  // The robot and the camera written after the poses that need them: joints and points are checked
  // and converted once the file is read.
  std::string poses = "[";
  for (int i = 0; i < 50; ++i) {
    poses += std::string(i ? "," : "") + R"({"name": "p)" + std::to_string(i) + R"(", "joints_deg": [)" +
             std::to_string(i) + R"(, 20, -30, 40, 50, 60], "cam_from_object": )" + kIdentity + R"(, "points": [)";
    for (int k = 0; k < 8; ++k)
      poses += std::string(k ? "," : "") + "{\"object\": [" + std::to_string(k) + ", 1, 0], \"image\": [" +
               std::to_string(10 + k + i) + ", 20]}";
    poses += "]}";
  }
  poses += "]";
  const std::string camera = R"({"model": "opencv", "fx": 800, "fy": 800, "cx": 320, "cy": 240, "image_size": [640, 480]})";
  const std::string text = R"({"poses": )" + poses + R"(, "robot": "aid-v5", "camera": )" + camera + "}";
  const std::string path = WriteTemp("order.json", text);
  const HandEyeData streamed = ReadHandEyeData(path);
  fs::remove(path);
  const HandEyeData document = HandEyeDataFromJson(JsonField(ParseJsonText(text, "D.json"), "D.json"));
  ASSERT_EQ(streamed.poses.size(), 50u);
  EXPECT_EQ(HandEyeDataToJson(streamed.poses, &*streamed.camera), HandEyeDataToJson(document.poses, &*document.camera));
  EXPECT_EQ(streamed.poses[49].name, "p49");
  EXPECT_EQ(streamed.poses[49].points[7].image, Eigen::Vector2d(66, 20));
  EXPECT_EQ(streamed.robot, "aid-v5");
}

TEST(HandEyeJson, JointsThroughThePresetRobot) {
  const std::string text = std::string(R"({"robot": "aid-v5", "poses": [{"joints_deg": [10, 20, -30, 40, 50, 60], "cam_from_object": )") +
                           kIdentity + "}]}";
  const HandEyeData d = HandEyeDataFromJson(JsonField(ParseJsonText(text, "D.json"), "D.json"));
  JointVector q;
  q << 10, 20, -30, 40, 50, 60;
  const Rigid3 expected = RobotModel::AidV5().BaseFromWrist(q * RadFromDeg(1.0));
  EXPECT_LT(TranslationDistance(d.poses[0].base_from_wrist, expected), 1e-9);
  EXPECT_LT(RotationDistance(d.poses[0].base_from_wrist, expected), 1e-12);
  EXPECT_EQ(d.robot, "aid-v5");
}

TEST(HandEyeJson, JointsThroughARobotFileOrAnInlineDescription) {
  // The robot as a ROBOT.json file next to DATA.json, and inline: both give the preset's pose.
  const auto dir = std::filesystem::temp_directory_path() / ("eih_he_robot_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string robot_json = RobotToJson(RobotModel::AidV5()).dump();
  std::ofstream(dir / "arm.json") << robot_json;
  JointVector q;
  q << 10, 20, -30, 40, 50, 60;
  const Rigid3 expected = RobotModel::AidV5().BaseFromWrist(q * RadFromDeg(1.0));
  const std::string poses =
      std::string(R"("poses": [{"joints_deg": [10, 20, -30, 40, 50, 60], "cam_from_object": )") + kIdentity + "}]}";
  const std::string data_path = (dir / "D.json").string();
  for (const std::string& robot : {std::string("\"arm.json\""), robot_json}) {
    const std::string text = "{\"robot\": " + robot + ", " + poses;
    const HandEyeData d = HandEyeDataFromJson(JsonField(ParseJsonText(text, data_path), data_path));
    EXPECT_LT(TranslationDistance(d.poses[0].base_from_wrist, expected), 1e-9);
    EXPECT_LT(RotationDistance(d.poses[0].base_from_wrist, expected), 1e-12);
  }
  std::filesystem::remove_all(dir);
}

TEST(HandEyeJson, PointsGivePoseThroughEstimatePose) {
  const Camera cam = Camera::Rr0994(800, 800, 320, 240, 0, 640, 480);
  const Rigid3 cam_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(0.2, -0.1, 0.3), Eigen::Vector3d(10, -20, 600));
  HandEyePose p;
  p.name = "v";
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 5; ++j) {
      const Eigen::Vector3d x(30.0 * i - 75, 30.0 * j - 60, 0.0);
      Eigen::Vector2d px;
      cam.Project(cam_from_object * x, &px);
      p.points.push_back({x, px});
    }
  const nlohmann::json j = HandEyeDataToJson({p}, &cam);
  HandEyeData d = HandEyeDataFromJson(JsonField(j, "D.json"));
  // The codec reads; the pose is a separate step.
  ASSERT_EQ(d.num_from_points, 0);
  EXPECT_FALSE(d.poses[0].cam_from_object);
  EstimateMissingCamFromObject(&d);
  ASSERT_EQ(d.num_from_points, 1);
  ASSERT_TRUE(d.poses[0].cam_from_object);
  EXPECT_LT(TranslationDistance(*d.poses[0].cam_from_object, cam_from_object), 1e-6);
  EXPECT_EQ(d.poses[0].points.size(), 30u);
}

// Points from which no pose can be estimated (all on one line) fail in the estimation step, naming
// the file and the pose's field; the codec alone accepts them.
TEST(HandEyeJson, PointsOnALineFailInTheEstimationStepWithTheirField) {
  const Camera cam = Camera::Rr0994(800, 800, 320, 240, 0, 640, 480);
  HandEyePose p;
  p.name = "v";
  p.cam_from_object = std::nullopt;
  for (int i = 0; i < 8; ++i) p.points.push_back({Eigen::Vector3d(10.0 * i, 0.0, 0.0), Eigen::Vector2d(300.0 + 5 * i, 240.0)});
  const nlohmann::json j = HandEyeDataToJson({p}, &cam);
  HandEyeData d = HandEyeDataFromJson(JsonField(j, "D.json"));
  try {
    EstimateMissingCamFromObject(&d);
    ADD_FAILURE() << "collinear points accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("D.json: field 'poses[0].points': cannot estimate cam_from_object from the points", 0), 0u) << what;
  }
}

// A robot name longer than a file name may be (fuzz finding: std::filesystem threw ENAMETOOLONG
// past the reader) is an unknown robot, reported like any other.
TEST(HandEyeJson, RobotNameLongerThanAFileNameIsAnUnknownRobot) {
  const std::string name(300, 'a');
  const nlohmann::json j = {{"robot", name},
                            {"poses", {{{"joints", {0, 0, 0, 0, 0, 0}},
                                        {"cam_from_object", {{"rotation_vector", {0, 0, 0}}, {"translation", {0, 0, 1}}}}}}}};
  try {
    HandEyeDataFromJson(JsonField(j, "D.json"));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("D.json: field 'robot': unknown robot '" + name + "'", 0), 0u) << e.what();
  }
}

TEST(HandEyeJson, ResultRoundTrip) {
  HandEyeResult r;
  r.status = Status::kOk;
  r.method = HandEyeMethod::kTsai;
  r.wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.01, 0.02, -0.03), Eigen::Vector3d(0, -8, 189));
  r.base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(1, 2, 3));
  const std::string path = WriteTemp("x.json", HandEyeResultToJson(r).dump());
  const HandEyeFile f = ReadHandEyeFile(path);
  EXPECT_LT(TranslationDistance(f.wrist_from_cam, r.wrist_from_cam), 1e-12);
  EXPECT_LT(RotationDistance(f.wrist_from_cam, r.wrist_from_cam), 1e-12);
  ASSERT_TRUE(f.base_from_object);
  EXPECT_EQ(f.method, "tsai");
  fs::remove(path);
}

// An eye-to-hand refine result (base_from_cam, wrist_from_object, noise) reads back under the
// strict reader: every key the writer emits is allowed.
TEST(HandEyeJson, EyeToHandRefineResultRoundTrip) {
  HandEyeResult r;
  r.status = Status::kOk;
  r.method = HandEyeMethod::kRefine;
  r.mount = HandEyeMount::kEyeToHand;
  r.wrist_from_cam = Rigid3::FromRotationVector(Eigen::Vector3d(0.5, -1.0, 2.0), Eigen::Vector3d(900, 100, 700));
  r.base_from_object = Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(10, -20, 90));
  r.noise.estimated = true;
  r.noise.robot_rotation = 1e-3;
  const std::string path = WriteTemp("x_eth.json", HandEyeResultToJson(r).dump());
  const HandEyeFile f = ReadHandEyeFile(path);
  EXPECT_EQ(f.mount, HandEyeMount::kEyeToHand);
  EXPECT_LT(TranslationDistance(f.wrist_from_cam, r.wrist_from_cam), 1e-12);
  ASSERT_TRUE(f.base_from_object);
  EXPECT_LT(TranslationDistance(*f.base_from_object, r.base_from_object), 1e-12);
  fs::remove(path);
}

// ---- published data (../shared/data, see INDEX.md) -----------------------------------------------

std::string SharedData(const std::string& sub) { return std::string(EYEINHAND_SHARED_DATA_DIR) + "/" + sub; }

// Folder 13: ViSP 2018 pose pairs, eye-in-hand. Published eMc (two ViSP versions):
//   2018 doc:   t = (0.053368, -0.00824109, -0.0454391) m,       tu = (-0.0239162, -0.0785807, 1.57397)
//   later doc:  t = (0.05345567, -0.00951698, -0.04510224) m,    tu = (-0.0234728, -0.0793884, 1.5745872)
// The two published solutions differ by 1.3 mm and 0.06 degree (same data, different ViSP
// solvers). Our refinement predicts sd of about (0.16, 0.14, 0.19) degree and 1.0-1.2 mm per axis on
// this set; every solver must land within two combined sd (twice the norm of the per-axis sd) of
// both published solutions: with equal per-axis sd, |e| > 2 |sd| has the probability of
// chi-square(3) > 12, 0.007 (one |sd| would be exceeded 39% of the time).
TEST(PublishedHandEye, Visp2018PosePairs) {
  const std::string dir = SharedData("visp_handeye_2018_poses");
  if (!fs::exists(dir + "/pose_fPe_1.yaml")) GTEST_SKIP() << dir << " not present";
  std::vector<HandEyePose> poses;
  for (int i = 1; i <= 8; ++i) {
    HandEyePose p;
    p.name = "pose" + std::to_string(i);
    p.base_from_wrist = ReadVispPoseYaml(dir + "/pose_fPe_" + std::to_string(i) + ".yaml", 1000.0);
    p.cam_from_object = ReadVispPoseYaml(dir + "/pose_cPo_" + std::to_string(i) + ".yaml", 1000.0);
    poses.push_back(p);
  }
  const Rigid3 published_2018 = Rigid3::FromRotationVector(Eigen::Vector3d(-0.0239162, -0.0785807, 1.57397),
                                                           Eigen::Vector3d(53.368, -8.24109, -45.4391));
  const Rigid3 published_later =
      Rigid3::FromRotationVector(Eigen::Vector3d(-0.0234728216, -0.07938837693, 1.574587196),
                                 Eigen::Vector3d(53.45567035, -9.516983454, -45.10223842));
  HandEyeOptions ro;
  const HandEyeResult refined = CalibrateHandEye(poses, ro);
  ASSERT_TRUE(refined.IsUsable()) << refined.message;
  ASSERT_TRUE(refined.has_covariance);
  const double rot_tol = 2.0 * refined.rotation_sd_deg.norm(), trans_tol = 2.0 * refined.translation_sd.norm();
  EXPECT_LT(rot_tol, 1.0);
  EXPECT_LT(trans_tol, 6.0);
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
    HandEyeOptions o;
    o.method = m;
    const HandEyeResult r = CalibrateHandEye(poses, o);
    ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
    for (const Rigid3* pub : {&published_2018, &published_later}) {
      EXPECT_LT(TranslationDistance(r.wrist_from_cam, *pub), trans_tol) << HandEyeMethodName(m);
      EXPECT_LT(DegFromRad(RotationDistance(r.wrist_from_cam, *pub)), rot_tol) << HandEyeMethodName(m);
    }
  }
}

// Folder 15: MoveIt pose samples, eye-to-hand (camera fixed in the world, target on the gripper),
// read as they are (base_from_wrist = eef_wrt_world, cam_from_object = obj_wrt_sensor) and solved
// with the eye-to-hand mount: X = base_from_cam. Reference (handeye_solver_test.cpp): camera
// translation (0.659, -0.249, 0.830) m and eulerAngles(0,1,2) (0.230, -2.540, 1.950), which
// MoveIt accepts to Eigen isApprox(..., 0.01) (|d| <= 0.01 |v|: 11 mm). Required here: 3 mm and
// 0.5 degree, beside the 0.5 mm and 0.05 degree to which the reference is printed.
TEST(PublishedHandEye, MoveitEyeToHand) {
  const std::string path = SharedData("moveit_calibration_pose_samples/pose_samples.json");
  if (!fs::exists(path)) GTEST_SKIP() << path << " not present";
  const auto samples = ReadMoveitPoseSamples(path, 1.0);
  ASSERT_EQ(samples.size(), 50u);
  std::vector<HandEyePose> poses;
  for (size_t i = 0; i < samples.size(); ++i) {
    HandEyePose p;
    p.name = "s" + std::to_string(i);
    p.base_from_wrist = samples[i].first;
    p.cam_from_object = samples[i].second;
    poses.push_back(p);
  }
  const Eigen::Vector3d t_ref(0.659, -0.249, 0.830);
  const Eigen::Matrix3d r_ref = (Eigen::AngleAxisd(0.230, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(-2.540, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(1.950, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
  for (HandEyeMethod m : {HandEyeMethod::kTsai, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
                          HandEyeMethod::kShah, HandEyeMethod::kRefine}) {
    HandEyeOptions o;
    o.method = m;
    o.mount = HandEyeMount::kEyeToHand;
    const HandEyeResult r = CalibrateHandEye(poses, o);
    ASSERT_TRUE(r.IsUsable()) << HandEyeMethodName(m) << ": " << r.message;
    const Rigid3& base_from_cam = r.wrist_from_cam;  // X of the eye-to-hand mount
    EXPECT_LT((base_from_cam.translation - t_ref).norm(), 0.003) << HandEyeMethodName(m);
    EXPECT_LT(DegFromRad(AngleBetween(base_from_cam.rotation, r_ref)), 0.5) << HandEyeMethodName(m);
  }
}

}  // namespace
}  // namespace eyeinhand
