#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/io/pose_formats.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/robot/robot_model.h"
#include "eyeinhand/io/robot_json.h"

#include <filesystem>
#include "eyeinhand/util/error.h"

namespace eyeinhand {

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return JsonArray(v); }

nlohmann::json RigidJson(const Rigid3& t) { return JsonMatrix(t.ToMatrix()); }

nlohmann::json OptionalNumber(const std::optional<double>& v) {
  return v ? JsonNumber(*v) : nlohmann::json(nullptr);
}

PointObservation PointFromJson(const JsonField& p) {
  p.AllowOnly({"object", "image"}, "a point");
  PointObservation o;
  o.object = p["object"].Vector<3>();
  o.image = p["image"].Vector<2>();
  return o;
}

// A DATA.json pose: a rigid 4x4 row-major matrix (io/json_util.h), or a pose object with its
// rotation named explicitly (io/pose_formats.h: rotation vector, quaternion_xyzw / quaternion_wxyz, ...).
Rigid3 DataPoseFromJson(const JsonField& field) {
  if (field.IsObject()) return PoseObjectFromJson(field);
  return RigidFromJson(field);
}

}  // namespace

namespace {

// What one pose of DATA.json says by itself, beside its HandEyePose: its joints and points are
// checked against the robot and the camera once the whole file is read (they may come after the
// poses).
struct PoseRecord {
  bool has_joints = false, joints_deg = false, has_points = false;
  std::vector<double> joints;
};

// The poses of a file as they are read: the HandEyePoses kept as they will be returned (a large
// file is not copied again), and their records.
struct PoseRecords {
  std::vector<HandEyePose> poses;
  std::vector<PoseRecord> records;
  std::size_t num_poses = 0;  // in the file; only the first kMaxHandEyePoses are kept
};

void AddPose(const JsonField& pf, PoseRecords* out) {
  const std::size_t index = out->num_poses++;
  if (index >= kMaxHandEyePoses) return;  // refused with the count by the codec
  HandEyePose& pose = out->poses.emplace_back();
  PoseRecord& r = out->records.emplace_back();
  pf.AllowOnly({"name", "base_from_wrist", "joints", "joints_deg", "cam_from_object", "points"}, "a pose");
  pose.name = "pose" + std::to_string(index);
  if (auto n = pf.Find("name")) pose.name = n->NonEmptyString();
  const bool has_m = pf.Has("base_from_wrist"), has_q = pf.Has("joints"), has_qd = pf.Has("joints_deg");
  if (int(has_m) + int(has_q) + int(has_qd) != 1)
    pf.Fail("expected exactly one of 'base_from_wrist', 'joints', 'joints_deg'");
  if (has_m) {
    pose.base_from_wrist = DataPoseFromJson(pf["base_from_wrist"]);
  } else {
    r.has_joints = true;
    r.joints_deg = has_qd;
    r.joints = pf[has_q ? "joints" : "joints_deg"].Numbers();
  }
  if (auto c = pf.Find("cam_from_object")) pose.cam_from_object = DataPoseFromJson(*c);
  if (auto pts = pf.Find("points")) {
    pts->RequireArray();
    r.has_points = true;
    pose.points.reserve(pts->Size());
    for (size_t k = 0; k < pts->Size(); ++k) pose.points.push_back(PointFromJson((*pts)[k]));
  }
}

// The codec over a document without its poses' elements, which are in `read`.
HandEyeData HandEyeDataFromRecords(const JsonField& root, PoseRecords read) {
  root.AllowOnly({"camera", "robot", "poses"}, "hand-eye data");
  HandEyeData data;
  data.file = root.file();
  if (auto cam = root.Find("camera")) data.camera = CameraFromJson(*cam);
  std::optional<RobotModel> robot;
  if (auto r = root.Find("robot")) {
    if (r->IsObject()) {  // an inline ROBOT.json description
      robot = RobotFromJson(*r);
      data.robot = "inline";
    } else {
      const std::string name = r->NonEmptyString();
      robot = RobotModel::Preset(name);
      if (!robot) {
        // A ROBOT.json file, relative to the folder of DATA.json.
        std::filesystem::path path(name);
        if (path.is_relative() && !r->file().empty())
          path = std::filesystem::path(r->file()).parent_path() / path;
        std::error_code ec;  // the throwing overload fails on a name too long for the system
        if (std::filesystem::is_regular_file(path, ec)) {
          robot = ReadRobot(path.string());
        } else {
          std::string list;
          for (const std::string& n : RobotModel::PresetNames()) list += (list.empty() ? "" : ", ") + n;
          r->Fail("unknown robot '" + name + "' (presets: " + list + "; or a ROBOT.json file)");
        }
      }
      data.robot = name;
    }
  }
  const JsonField poses = root["poses"];
  poses.RequireArray();
  if (read.num_poses == 0) poses.Fail("expected at least one pose");
  if (read.num_poses > kMaxHandEyePoses)
    poses.Fail(std::to_string(read.num_poses) + " poses, more than the limit of " + std::to_string(kMaxHandEyePoses));
  const auto fail = [&](const std::string& path, const std::string& condition) {
    throw InputError(FieldMessage(data.file, path, condition));
  };
  std::set<std::string> names;
  for (std::size_t i = 0; i < read.poses.size(); ++i) {
    const PoseRecord& r = read.records[i];
    const std::string path = poses.path() + "[" + std::to_string(i) + "]";
    HandEyePose& p = read.poses[i];
    if (!names.insert(p.name).second) fail(path + ".name", "duplicate pose name '" + p.name + "'");
    if (r.has_joints) {
      const std::string field = path + (r.joints_deg ? ".joints_deg" : ".joints");
      if (!robot) fail(field, "joint values need a top-level 'robot' (a preset name, a ROBOT.json file or an inline description)");
      const int n = robot->num_joints();
      if (static_cast<int>(r.joints.size()) != n) fail(field, "expected " + std::to_string(n) + " finite numbers (one per joint)");
      JointValues jv(n);
      for (int k = 0; k < n; ++k)  // prismatic joints: length units in both forms
        jv(k) = !r.joints_deg || robot->joint(k).type == JointType::kPrismatic ? r.joints[k] : RadFromDeg(r.joints[k]);
      p.base_from_wrist = robot->BaseFromWrist(jv);
    }
    if (r.has_points) {
      if (!data.camera) fail(path + ".points", "image points need a top-level 'camera'");
      if (!p.cam_from_object && static_cast<int>(p.points.size()) < kMinPointsPerView)
        fail(path + ".points", "expected at least " + std::to_string(kMinPointsPerView) + " points to estimate the pose");
    }
    if (!p.cam_from_object && p.points.empty()) fail(path, "expected 'cam_from_object' or 'points'");
  }
  data.poses = std::move(read.poses);
  return data;
}

}  // namespace

HandEyeData HandEyeDataFromJson(const JsonField& root) {
  root.RequireObject();
  PoseRecords read;
  if (auto poses = root.Find("poses"); poses && poses->IsArray()) {
    if (poses->Size() > kMaxHandEyePoses) {
      read.num_poses = poses->Size();
    } else {
      for (std::size_t i = 0; i < poses->Size(); ++i) AddPose((*poses)[i], &read);
    }
  }
  return HandEyeDataFromRecords(root, std::move(read));
}

HandEyeData ReadHandEyeData(const std::string& path) {
  // The poses are read one at a time as the file is parsed (the bulk of a large file): only their
  // records are kept, not their document.
  PoseRecords read;
  JsonArrayStream stream;
  stream.path = {"poses"};
  stream.element = [&](const JsonField& pose, const std::vector<std::size_t>&) { AddPose(pose, &read); };
  const JsonDocument doc = ReadJsonFile(path, stream);
  HandEyeData data = HandEyeDataFromRecords(JsonField(doc.json, doc.file), std::move(read));
  EstimateMissingCamFromObject(&data);
  return data;
}

nlohmann::json HandEyeDataToJson(const std::vector<HandEyePose>& poses, const Camera* camera) {
  nlohmann::json j;
  j["poses"] = nlohmann::json::array();
  for (const HandEyePose& p : poses) {
    nlohmann::json pj;
    pj["name"] = p.name;
    pj["base_from_wrist"] = RigidJson(p.base_from_wrist);
    if (p.cam_from_object) pj["cam_from_object"] = RigidJson(*p.cam_from_object);
    if (!p.points.empty()) {
      nlohmann::json pts = nlohmann::json::array();
      for (const PointObservation& o : p.points)
        pts.push_back({{"object", JsonArray(o.object)}, {"image", JsonArray(o.image)}});
      pj["points"] = pts;
    }
    j["poses"].push_back(pj);
  }
  if (camera) j["camera"] = CameraToJson(*camera);
  return j;
}

nlohmann::json HandEyeResultToJson(const HandEyeResult& r) {
  nlohmann::json j;
  j["method"] = std::string(HandEyeMethodName(r.method));
  j["status"] = std::string(StatusName(r.status));
  j["message"] = r.message;
  j["mount"] = std::string(HandEyeMountName(r.mount));
  if (!r.IsUsable()) return j;
  const bool eth = r.mount == HandEyeMount::kEyeToHand;
  j[eth ? "base_from_cam" : "wrist_from_cam"] = RigidJson(r.wrist_from_cam);
  j["rotation_vector_deg"] = Vec3(r.wrist_from_cam.RotationVector() * DegFromRad(1.0));
  j["rotation_angle_deg"] = JsonNumber(DegFromRad(r.wrist_from_cam.RotationVector().norm()));
  j["translation"] = Vec3(r.wrist_from_cam.translation);
  if (r.has_covariance) {
    j["stddev"] = {{"rotation_deg", Vec3(r.rotation_sd_deg)}, {"translation", Vec3(r.translation_sd)}};
    j["covariance"] = JsonMatrix(r.covariance);
    if (r.has_robust_covariance) {
      j["model_covariance"] = JsonMatrix(r.model_covariance);
      j["robust_covariance"] = JsonMatrix(r.robust_covariance);
    }
    j["variance_factor"] = JsonNumber(r.variance_factor);
  } else {
    j["stddev"] = nullptr;
    j["covariance"] = nullptr;
  }
  const std::string z = eth ? "wrist_from_object" : "base_from_object";
  j[z] = RigidJson(r.base_from_object);
  j[z + "_rotation_vector_deg"] = Vec3(r.base_from_object.RotationVector() * DegFromRad(1.0));
  j[z + "_translation"] = Vec3(r.base_from_object.translation);
  if (r.method == HandEyeMethod::kRefine) {
    const HandEyeNoiseEstimate& n = r.noise;
    nlohmann::json nj = {{"estimated", n.estimated},
                         {"robot_rotation_deg", JsonNumber(DegFromRad(n.robot_rotation))},
                         {"robot_translation", JsonNumber(n.robot_translation)},
                         {"translation", JsonNumber(n.translation)}};
    if (!r.refined_on_points) {
      nj["camera_rotation_deg"] = JsonNumber(DegFromRad(n.camera_rotation));
      nj["target_rotation_deg"] = JsonNumber(DegFromRad(n.target_rotation));
      nj["camera_translation"] = JsonNumber(n.camera_translation);
    }
    nj["pixel"] = OptionalNumber(n.pixel);
    if (n.robot_rotation_base_axes)
      nj["robot_rotation_base_axes_deg"] = Vec3(*n.robot_rotation_base_axes * DegFromRad(1.0));
    j["noise"] = nj;
  }
  j["refined_on_points"] = r.refined_on_points;
  j["rotation_condition"] = JsonNumber(r.rotation_condition);
  j["translation_condition"] = JsonNumber(r.translation_condition);
  j["num_poses"] = r.num_poses;
  j["pairs_used"] = r.num_pairs_used;
  j["pairs_dropped"] = r.num_pairs_dropped;
  j["rms_rotation_deg"] = JsonNumber(r.rms_rotation_deg);
  j["rms_translation"] = JsonNumber(r.rms_translation);
  j["rms_px"] = OptionalNumber(r.rms_px);
  j["iterations"] = r.iterations;
  j["outliers"] = r.outliers;
  nlohmann::json res = nlohmann::json::array();
  for (const HandEyePoseResidual& p : r.residuals) {
    nlohmann::json pj = {{"name", p.name},
                         {"rotation_deg", JsonNumber(p.rotation_deg)},
                         {"translation", JsonNumber(p.translation)},
                         {"outlier", p.outlier},
                         {"used", p.used}};
    pj["rms_px"] = OptionalNumber(p.rms_px);
    pj["loo_rotation_deg"] = OptionalNumber(p.loo_rotation_deg);
    pj["loo_translation"] = OptionalNumber(p.loo_translation);
    res.push_back(pj);
  }
  j["residuals"] = res;
  if (r.camera) j["camera"] = CameraToJson(*r.camera);
  return j;
}

nlohmann::json ChainValidationToJson(const ChainValidation& v) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(v.status));
  j["message"] = v.message;
  if (!v.IsUsable()) return j;
  j["mean_base_from_object"] = RigidJson(v.mean_base_from_object);
  j["max_rotation_deg"] = JsonNumber(v.max_rotation_deg);
  j["rms_rotation_deg"] = JsonNumber(v.rms_rotation_deg);
  j["max_translation"] = JsonNumber(v.max_translation);
  j["rms_translation"] = JsonNumber(v.rms_translation);
  j["rms_px"] = OptionalNumber(v.rms_px);
  nlohmann::json poses = nlohmann::json::array();
  for (const ChainPoseValidation& p : v.poses) {
    nlohmann::json pj = {{"name", p.name},
                         {"base_from_object", RigidJson(p.base_from_object)},
                         {"rotation_deg", JsonNumber(p.rotation_deg)},
                         {"translation", JsonNumber(p.translation)}};
    pj["rms_px"] = OptionalNumber(p.rms_px);
    poses.push_back(pj);
  }
  j["poses"] = poses;
  return j;
}

nlohmann::json CrossValidationToJson(const CrossValidation& cv) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(cv.status));
  j["message"] = cv.message;
  j["rms_px"] = OptionalNumber(cv.rms_px);
  j["rms_rotation_deg"] = JsonNumber(cv.rms_rotation_deg);
  j["rms_translation"] = JsonNumber(cv.rms_translation);
  nlohmann::json folds = nlohmann::json::array();
  for (const CrossValidationFold& f : cv.folds) {
    nlohmann::json fj = {{"train", f.train},
                         {"test", f.test},
                         {"status", std::string(StatusName(f.status))},
                         {"rms_rotation_deg", JsonNumber(f.rms_rotation_deg)},
                         {"rms_translation", JsonNumber(f.rms_translation)}};
    fj["wrist_from_cam"] = RigidJson(f.wrist_from_cam);
    fj["rms_px"] = OptionalNumber(f.rms_px);
    fj["max_px"] = OptionalNumber(f.max_px);
    folds.push_back(fj);
  }
  j["folds"] = folds;
  return j;
}

HandEyeFile ReadHandEyeFile(const std::string& path) {
  const JsonDocument doc = ReadJsonFile(path);
  return HandEyeFileFromJson(JsonField(doc.json, doc.file));
}

HandEyeFile HandEyeFileFromJson(const JsonField& root) {
  // Every key HandEyeResultToJson and `eyeinhand handeye` write (X.json is an output read back).
  root.AllowOnly({"method", "status", "message", "wrist_from_cam", "rotation_vector_deg", "rotation_angle_deg",
                  "translation", "stddev", "covariance", "model_covariance", "robust_covariance", "variance_factor",
                  "base_from_object",
                  "base_from_object_rotation_vector_deg", "base_from_object_translation", "refined_on_points",
                  "rotation_condition", "translation_condition", "num_poses", "pairs_used", "pairs_dropped",
                  "rms_rotation_deg", "rms_translation", "rms_px", "iterations", "outliers", "residuals", "camera",
                  "data", "methods", "poses_from_points", "max_pose_rms_px", "mount", "base_from_cam",
                  "wrist_from_object", "wrist_from_object_rotation_vector_deg", "wrist_from_object_translation",
                  "noise"},
                 "a hand-eye result");
  HandEyeFile f;
  if (auto m = root.Find("mount")) {
    const auto mount = HandEyeMountFromName(m->String());
    if (!mount) m->Fail("expected \"eye-in-hand\" or \"eye-to-hand\"");
    f.mount = *mount;
  } else if (root.Has("base_from_cam")) {
    f.mount = HandEyeMount::kEyeToHand;
  }
  const bool eth = f.mount == HandEyeMount::kEyeToHand;
  if (eth) {
    f.wrist_from_cam = RigidFromJson(root["base_from_cam"]);
    if (auto z = root.Find("wrist_from_object"); z && !z->IsNull()) f.base_from_object = RigidFromJson(*z);
  } else if (root.Has("wrist_from_cam")) {
    f.wrist_from_cam = RigidFromJson(root["wrist_from_cam"]);
  } else if (root.Has("rotation_vector_deg")) {
    f.wrist_from_cam = Rigid3::FromRotationVector(root["rotation_vector_deg"].Vector<3>() * RadFromDeg(1.0),
                                                  root["translation"].Vector<3>());
  } else {
    root.Fail("missing 'wrist_from_cam' (or 'rotation_vector_deg' + 'translation')");
  }
  if (!eth)
    if (auto z = root.Find("base_from_object"); z && !z->IsNull()) f.base_from_object = RigidFromJson(*z);
  if (auto m = root.Find("method")) f.method = m->String();
  return f;
}

std::vector<std::pair<Rigid3, Rigid3>> ReadMoveitPoseSamples(const std::string& path, double scale) {
  const JsonDocument doc = ReadJsonFile(path);
  const JsonField root(doc.json, doc.file);
  root.RequireArray();
  std::vector<std::pair<Rigid3, Rigid3>> out;
  for (size_t i = 0; i < root.Size(); ++i) {
    const JsonField item = root[i];
    item.RequireArray();
    if (item.Size() != 2) item.Fail("expected [eef_wrt_world, obj_wrt_sensor]");
    Rigid3 a = RigidFromJson(item[0]), b = RigidFromJson(item[1]);
    a.translation *= scale;
    b.translation *= scale;
    out.emplace_back(a, b);
  }
  return out;
}

}  // namespace eyeinhand
