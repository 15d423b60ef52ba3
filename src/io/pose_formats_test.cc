#include "eyeinhand/io/pose_formats.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("eyeinhand_pose_formats_" + name);
  std::ofstream(p) << text;
  return p.string();
}

// The published data (../shared/data, INDEX.md); EYEINHAND_SHARED_DATA_DIR in the environment
// overrides the build's path (a work tree elsewhere).
std::string SharedData(const std::string& sub) {
  const char* env = std::getenv("EYEINHAND_SHARED_DATA_DIR");
  return std::string(env ? env : EYEINHAND_SHARED_DATA_DIR) + "/" + sub;
}

std::string ErrorOf(const std::string& json) {
  try {
    PoseObjectFromJson(JsonField(nlohmann::json::parse(json), "d.json", "poses[0].base_from_wrist"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PoseObject, EveryRotationFormGivesTheSamePose) {
  const Rigid3 truth = Rigid3::FromRotationVector(Eigen::Vector3d(0.3, -0.5, 1.1), Eigen::Vector3d(1, 2, 3));
  const Eigen::Quaterniond q(truth.rotation);
  const Eigen::Vector3d v = VectorFromRotation(truth.rotation);
  nlohmann::json t = {1, 2, 3};
  const std::vector<nlohmann::json> forms = {
      {{"matrix", JsonMatrix(truth.ToMatrix())}},
      {{"rotation_matrix", JsonMatrix(truth.rotation)}, {"translation", t}},
      {{"rotation_vector", {v.x(), v.y(), v.z()}}, {"translation", t}},
      {{"rotation_vector_deg", {DegFromRad(v.x()), DegFromRad(v.y()), DegFromRad(v.z())}}, {"translation", t}},
      {{"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}, {"translation", t}},
      {{"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation", t}}};
  for (const nlohmann::json& f : forms) {
    const Rigid3 p = PoseObjectFromJson(JsonField(f, "d.json"));
    EXPECT_LT((p.ToMatrix() - truth.ToMatrix()).norm(), 1e-12) << f.dump();
  }
  // The two quaternion orders differ: reading wxyz data as xyzw gives another rotation.
  const nlohmann::json swapped = {{"quaternion_xyzw", {q.w(), q.x(), q.y(), q.z()}}, {"translation", t}};
  EXPECT_GT(AngleBetween(PoseObjectFromJson(JsonField(swapped, "d.json")).rotation, truth.rotation), 0.1);
}

TEST(PoseObject, ErrorsNameTheFieldAndTheProblem) {
  EXPECT_NE(ErrorOf(R"({"quaternion": [0,0,0,1], "translation": [0,0,0]})").find("unknown key 'quaternion'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"translation": [0,0,0]})").find("no rotation"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"quaternion_xyzw": [0,0,0,1], "rotation_vector": [0,0,0], "translation": [0,0,0]})")
                .find("more than one rotation"),
            std::string::npos);
  const std::string q = ErrorOf(R"({"quaternion_wxyz": [2,0,0,0], "translation": [0,0,0]})");
  EXPECT_NE(q.find("poses[0].base_from_wrist.quaternion_wxyz"), std::string::npos) << q;
  EXPECT_NE(q.find("not a unit quaternion"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"rotation_vector": [0,0,0]})").find("missing 'translation'"), std::string::npos);
}

TEST(PoseObject, DataJsonTakesPoseObjectsAndNJointReadings) {
  const nlohmann::json j = nlohmann::json::parse(R"({"robot": "franka-panda", "poses": [
    {"joints_deg": [0, 0, 0, 0, 0, 0, 0],
     "cam_from_object": {"quaternion_wxyz": [1, 0, 0, 0], "translation": [0, 0, 500]}},
    {"base_from_wrist": {"rotation_vector_deg": [0, 0, 90], "translation": [1, 2, 3]},
     "cam_from_object": {"quaternion_xyzw": [0, 0, 0, 1], "translation": [0, 0, 400]}}]})");
  const HandEyeData d = HandEyeDataFromJson(JsonField(j, "DATA.json"));
  ASSERT_EQ(d.poses.size(), 2u);
  EXPECT_LT((d.poses[0].base_from_wrist.translation - Eigen::Vector3d(88, 0, 926)).norm(), 1e-9);
  EXPECT_NEAR(d.poses[1].base_from_wrist.rotation(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(d.poses[1].cam_from_object->translation.z(), 400.0, 0.0);
  const nlohmann::json six = nlohmann::json::parse(R"({"robot": "franka-panda", "poses": [
    {"joints_deg": [0, 0, 0, 0, 0, 0], "cam_from_object": {"rotation_vector": [0, 0, 0], "translation": [0, 0, 1]}}]})");
  try {
    HandEyeDataFromJson(JsonField(six, "DATA.json"));
    ADD_FAILURE() << "6 readings for a 7-joint arm accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 7 finite numbers"), std::string::npos) << e.what();
  }
}

TEST(VispYaml, ReadsAPoseVectorAndRefusesUnknownKeys) {
  const std::string good = WriteTemp("good.yaml", "rows: 6\ncols: 1\ndata:\n  - [0.1]\n  - [-0.2]\n  - [0.3]\n"
                                                  "  - [0]\n  - [0]\n  - [1.5707963267948966]\n");
  const Rigid3 p = ReadVispPoseYaml(good, 1000.0);
  EXPECT_LT((p.translation - Eigen::Vector3d(100, -200, 300)).norm(), 1e-12);
  EXPECT_LT((VectorFromRotation(p.rotation) - Eigen::Vector3d(0, 0, kPi / 2)).norm(), 1e-15);
  auto error = [](const std::string& text) {
    const std::string path = WriteTemp("bad.yaml", text);
    try {
      ReadVispPoseYaml(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("rows: 6\ncols: 1\nunits: m\ndata: [[1],[2],[3],[4],[5],[6]]\n").find("'units': unknown key"),
            std::string::npos);
  EXPECT_NE(error("rows: 6\ncols: 1\ndata: [[1],[2],[3]]\n").find("expected 6 entries"), std::string::npos);
  EXPECT_NE(error("rows: 6\ncols: 1\ndata: [[1],[2],[x],[4],[5],[6]]\n").find("data[2]"), std::string::npos);
  EXPECT_NE(error("rows: [6\n").find("not valid YAML"), std::string::npos);
  fs::remove(good);
}

TEST(VispYaml, ReadsThePublishedSets) {
  // Every pose file of the published sets: the transform of the six numbers in the file's text.
  const std::regex number(R"([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)");
  for (const auto& [dir, num_files] : {std::pair<std::string, int>{"visp_handeye_2018_poses", 16},
                                       std::pair<std::string, int>{"visp_handeye_eye_in_hand_franka", 8}}) {
    const std::string d = SharedData(dir);
    if (!fs::exists(d)) GTEST_SKIP() << d << " not present";
    int files = 0;
    for (const auto& e : fs::directory_iterator(d)) {
      if (e.path().extension() != ".yaml") continue;
      std::ifstream in(e.path());
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const std::string data = text.substr(text.find("data:"));
      std::vector<double> v;
      for (auto it = std::sregex_iterator(data.begin(), data.end(), number); it != std::sregex_iterator(); ++it)
        v.push_back(std::stod(it->str()));
      ASSERT_EQ(v.size(), 6u) << e.path();
      const Rigid3 expected = Rigid3::FromRotationVector(Eigen::Vector3d(v[3], v[4], v[5]),
                                                         1000.0 * Eigen::Vector3d(v[0], v[1], v[2]));
      const Rigid3 read = ReadVispPoseYaml(e.path().string(), 1000.0);
      EXPECT_LT((read.ToMatrix() - expected.ToMatrix()).norm(), 1e-12) << e.path();
      ++files;
    }
    EXPECT_EQ(files, num_files) << d;
  }
}

TEST(PoseStream, ReadsCsvAndTumAndChecksEveryLine) {
  const std::string csv = WriteTemp("s.csv", "t,x,y,z,qx,qy,qz,qw\n0.0, 1, 2, 3, 0, 0, 0, 1\n"
                                             "0.1, 1, 2, 3, 0, 0, 0.7071067811865476, 0.7071067811865476\n"
                                             "0.1, 1, 2, 3, 0, 0, 0.7071067811865476, 0.7071067811865476\n");
  const PoseStream s = ReadPoseStream(csv, PoseStreamFormat::kCsv, 1000.0);
  ASSERT_EQ(s.poses.size(), 2u);
  EXPECT_EQ(s.duplicates_dropped, 1);
  EXPECT_LT((s.poses[1].pose.translation - Eigen::Vector3d(1000, 2000, 3000)).norm(), 1e-9);
  EXPECT_NEAR(VectorFromRotation(s.poses[1].pose.rotation).z(), kPi / 2, 1e-12);
  const std::string tum = WriteTemp("s.tum", "# timestamp tx ty tz qx qy qz qw\n1 0 0 0 0 0 0 1\n2 0 0 1 0 0 0 1\n");
  EXPECT_EQ(ReadPoseStream(tum, PoseStreamFormat::kTum).poses.size(), 2u);
  auto error = [](const std::string& text, PoseStreamFormat f) {
    const std::string path = WriteTemp("bad.csv", text);
    try {
      ReadPoseStream(path, f);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("0,0,0,0,0,0,0,1\n1,0,0,0,0,0,1\n", PoseStreamFormat::kCsv).find("line 2: expected 8 values"),
            std::string::npos);
  // An earlier sample sent again later is a repeat (dropped); a late sample is put in order.
  const std::string resent =
      WriteTemp("r.csv", "0,0,0,0,0,0,0,1\n1,0,0,1,0,0,0,1\n2,0,0,2,0,0,0,1\n1,0,0,1,0,0,0,1\n1.5,0,0,1.5,0,0,0,1\n");
  const PoseStream rs = ReadPoseStream(resent, PoseStreamFormat::kCsv);
  ASSERT_EQ(rs.poses.size(), 4u);
  EXPECT_EQ(rs.duplicates_dropped, 1);
  EXPECT_EQ(rs.out_of_order, 1);
  EXPECT_TRUE(IsTimeSorted(rs.poses));
  EXPECT_DOUBLE_EQ(rs.poses[2].time, 1.5);
  EXPECT_NE(error("0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n0,0,0,7,0,0,0,1\n", PoseStreamFormat::kCsv)
                .find("line 3: repeats time"),
            std::string::npos);
  EXPECT_NE(error("0,0,0,0,0,0,0,2\n1,0,0,0,0,0,0,1\n", PoseStreamFormat::kCsv).find("line 1: qx qy qz qw"),
            std::string::npos);
  EXPECT_NE(error("0,0,0,0,0,0,0,1\n0,0,0,5,0,0,0,1\n", PoseStreamFormat::kCsv).find("line 2: repeats time"),
            std::string::npos);
  EXPECT_NE(error("a,b\n0,0,0,0,0,0,0,1\nx,0,0,0,0,0,0,1\n", PoseStreamFormat::kCsv).find("line 3"),
            std::string::npos);
  fs::remove(csv);
  fs::remove(tum);
}

// Rotation inconsistency of the hand-eye chain: RMS over consecutive pose pairs of the angle
// between A X and X B (A: robot motion, B: camera motion), in degrees.
double ChainRotationRmsDeg(const std::vector<HandEyePose>& poses, const Rigid3& wrist_from_cam) {
  double ss = 0.0;
  int n = 0;
  for (size_t i = 1; i < poses.size(); ++i) {
    const Rigid3 A = poses[i - 1].base_from_wrist.Inverse() * poses[i].base_from_wrist;
    const Rigid3 B = *poses[i - 1].cam_from_object * poses[i].cam_from_object->Inverse();
    const double e = DegFromRad(AngleBetween((A * wrist_from_cam).rotation, (wrist_from_cam * B).rotation));
    ss += e * e;
    ++n;
  }
  return std::sqrt(ss / n);
}

// ETH ASL's hand_eye_calibration streams (INDEX.md folder 16): robot hand in base (`..._hinge` /
// `_hand`) and the tracked camera in the target frame (`target_ir` / `_camera`), unsynchronised.
// The data set states no offset or hand-eye result, so the estimate is checked against an
// independent criterion: the offset that makes the hand-eye chain most consistent (Park-Martin's
// translation residual on 60 aligned poses, scanned every 5 ms over +-40 ms around the estimate)
// must agree with the angular-speed estimate to 10 ms (two scan steps).
struct EthCheck {
  double offset = 0.0, correlation = 0.0, best_offset = 0.0, rms_at_estimate = 0.0, best_rms = 1e9;
  Rigid3 wrist_from_cam;
};

EthCheck CheckEthStreams(const std::string& robot_csv, const std::string& camera_csv) {
  EthCheck c;
  PoseInputOptions o;
  o.format = "csv";
  o.robot_poses = robot_csv;
  o.camera_poses = camera_csv;
  o.scale = 1000.0;
  PoseInputReport rep;
  ReadPoseInput(o, &rep);
  EXPECT_TRUE(rep.estimated);
  c.offset = rep.time_offset;
  c.correlation = rep.offset_correlation;
  const PoseStream robot = ReadPoseStream(robot_csv, PoseStreamFormat::kCsv, 1000.0);
  PoseStream camera = ReadPoseStream(camera_csv, PoseStreamFormat::kCsv, 1000.0);
  for (StampedPose& p : camera.poses) p.pose = p.pose.Inverse();
  HandEyeOptions ho;
  ho.method = HandEyeMethod::kParkMartin;
  for (int k = -8; k <= 8; ++k) {
    const double offset = c.offset + 0.005 * k;
    const auto pairs = AlignPoseStreams(robot.poses, camera.poses, offset, o.max_gap);
    std::vector<HandEyePose> poses;
    for (int i = 0; i < 60; ++i) {
      const auto& [base_from_wrist, cam_from_object] = pairs[i * (pairs.size() - 1) / 59];
      HandEyePose p;
      p.base_from_wrist = base_from_wrist;
      p.cam_from_object = cam_from_object;
      poses.push_back(p);
    }
    const HandEyeResult r = CalibrateHandEye(poses, ho);
    EXPECT_TRUE(r.IsUsable()) << r.message;
    if (r.rms_translation < c.best_rms) {
      c.best_rms = r.rms_translation;
      c.best_offset = offset;
    }
    if (k == 0) {
      c.rms_at_estimate = r.rms_translation;
      c.wrist_from_cam = r.wrist_from_cam;
    }
  }
  return c;
}

TEST(PublishedPoseStreams, EthAslRealAndSimTimeOffsets) {
  const std::string dir = SharedData("ethz_asl_handeye_robot_arm");
  if (!fs::exists(dir + "/robot_arm_sim_hand.csv")) GTEST_SKIP() << dir << " not present";
  const std::vector<std::pair<std::string, std::string>> sets = {
      {"robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv", "robot_arm_complete_bag_color_and_ir_target_ir.csv"},
      {"robot_arm_sim_hand.csv", "robot_arm_sim_camera.csv"}};
  for (const auto& [robot, camera] : sets) {
    const EthCheck c = CheckEthStreams(dir + "/" + robot, dir + "/" + camera);
    EXPECT_GT(c.correlation, 0.8) << robot;
    EXPECT_NEAR(c.offset, c.best_offset, 0.010) << robot;
    // Figures for docs/formats.md (printed by this test).
    std::printf("%s: offset %.4f s (correlation %.3f), chain-best %.4f s, Park translation rms %.2f mm "
                "(best %.2f), wrist_from_cam t = %s mm, r = %s deg\n",
                robot.c_str(), c.offset, c.correlation, c.best_offset, c.rms_at_estimate, c.best_rms,
                JsonArray(c.wrist_from_cam.translation).dump().c_str(),
                JsonArray(VectorFromRotation(c.wrist_from_cam.rotation) * (180.0 / kPi)).dump().c_str());
  }
}

}  // namespace
}  // namespace eyeinhand
