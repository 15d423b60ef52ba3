#include "eyeinhand/io/robot_json.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <filesystem>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/observations_json.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

namespace {

Eigen::Matrix3d RotationField(const JsonField& f) {
  if (auto rv = f.Find("rotation_vector_deg")) return RotationFromVector(rv->Vector<3>() * (kPi / 180.0));
  if (auto rm = f.Find("rotation_matrix")) return RotationFromJson(*rm);
  return Eigen::Matrix3d::Identity();
}

// The transform fields of an object that may hold other keys (a joint): 'matrix', or 'translation'
// with 'rotation_vector_deg' or 'rotation_matrix' (identity when absent).
Rigid3 TransformFields(const JsonField& f) {
  if (auto m = f.Find("matrix")) return RigidFromJson(*m);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  if (auto tf = f.Find("translation")) t = tf->Vector<3>();
  return Rigid3(RotationField(f), t);
}

}  // namespace

Rigid3 TransformFromJson(const JsonField& f) {
  f.AllowOnly({"matrix", "rotation_vector_deg", "rotation_matrix", "translation"}, "a transform");
  return TransformFields(f);
}

nlohmann::json TransformToJson(const Rigid3& t) {
  nlohmann::json j;
  j["rotation_vector_deg"] = JsonArray(VectorFromRotation(t.rotation) * (180.0 / kPi));
  j["translation"] = JsonArray(t.translation);
  j["matrix"] = JsonMatrix(t.ToMatrix());
  return j;
}

namespace {

JointType JointTypeField(const JsonField& f) {
  const std::string t = f.String();
  if (t == "revolute") return JointType::kRevolute;
  if (t == "prismatic") return JointType::kPrismatic;
  f.Fail("expected \"revolute\" or \"prismatic\"");
}

void CheckJointCount(const JsonField& list, const char* what) {
  list.RequireArray();
  if (list.Size() < 1 || list.Size() > static_cast<std::size_t>(kMaxJoints))
    list.Fail("expected 1 to " + std::to_string(kMaxJoints) + " " + what + ", got " + std::to_string(list.Size()));
}

}  // namespace

RobotModel RobotFromJson(const JsonField& root) {
  if (root.Has("dh"))
    root.AllowOnly({"name", "dh", "rows", "last_from_wrist"}, "a DH robot");
  else
    root.AllowOnly({"name", "joints", "last_from_wrist"}, "a robot");
  std::string name = "robot";
  if (auto n = root.Find("name")) name = n->NonEmptyString();
  if (auto dh = root.Find("dh")) {
    const std::string kind = dh->String();
    if (kind != "standard" && kind != "modified") dh->Fail("expected \"standard\" or \"modified\"");
    const JsonField rows = root["rows"];
    CheckJointCount(rows, "rows");
    std::vector<DhRow> table(rows.Size());
    for (std::size_t i = 0; i < rows.Size(); ++i) {
      const JsonField r = rows[i];
      r.AllowOnly({"a", "d", "alpha_deg", "offset_deg", "type"}, "a DH row");
      table[i].a = r.Find("a") ? r["a"].Number() : 0.0;
      table[i].d = r.Find("d") ? r["d"].Number() : 0.0;
      table[i].alpha = RadFromDeg(r.Find("alpha_deg") ? r["alpha_deg"].Number() : 0.0);
      table[i].theta_offset = RadFromDeg(r.Find("offset_deg") ? r["offset_deg"].Number() : 0.0);
      if (auto t = r.Find("type")) table[i].type = JointTypeField(*t);
    }
    if (kind == "standard") {
      if (auto l = root.Find("last_from_wrist"))
        l->Fail("a standard-DH table ends with its last row's Tz Tx Rx (no 'last_from_wrist')");
      return RobotModel::FromStandardDh(name, table);
    }
    Rigid3 last;
    if (auto l = root.Find("last_from_wrist")) last = TransformFromJson(*l);
    return RobotModel::FromModifiedDh(name, table, last);
  }
  const JsonField joints = root["joints"];
  CheckJointCount(joints, "joints");
  const int n = static_cast<int>(joints.Size());
  std::vector<Joint> js(n);
  for (int i = 0; i < n; ++i) {
    const JsonField j = joints[i];
    j.AllowOnly({"name", "type", "translation", "rotation_vector_deg", "rotation_matrix", "matrix", "axis",
                 "zero_deg", "zero"},
                "a joint");
    js[i].name = j.Find("name") ? j["name"].NonEmptyString() : "q" + std::to_string(i + 1);
    if (auto t = j.Find("type")) js[i].type = JointTypeField(*t);
    js[i].prev_from_joint_rest = TransformFields(j);
    const Eigen::Vector3d axis = j["axis"].Vector<3>();
    if (axis.norm() < 1e-9) j["axis"].Fail("axis must be non-zero");
    js[i].axis = axis.normalized();
    // A revolute joint's zero is an angle ("zero_deg"), a prismatic joint's a length ("zero").
    const bool prismatic = js[i].type == JointType::kPrismatic;
    if (auto z = j.Find(prismatic ? "zero_deg" : "zero"))
      z->Fail(prismatic ? "a prismatic joint's zero is a length: use 'zero'" : "a revolute joint's zero is an angle: use 'zero_deg'");
    if (prismatic) js[i].zero = j.Find("zero") ? j["zero"].Number() : 0.0;
    else js[i].zero = RadFromDeg(j.Find("zero_deg") ? j["zero_deg"].Number() : 0.0);
  }
  Rigid3 last;
  if (auto l = root.Find("last_from_wrist")) last = TransformFromJson(*l);
  return RobotModel(name, std::move(js), last);
}

RobotModel ReadRobot(const std::string& preset_or_path) {
  if (auto p = RobotModel::Preset(preset_or_path)) return *p;
  std::error_code ec;  // the throwing overload fails on a name too long for the system
  const bool looks_like_file = preset_or_path.find(".json") != std::string::npos ||
                               preset_or_path.find('/') != std::string::npos ||
                               std::filesystem::exists(preset_or_path, ec);
  if (!looks_like_file) {
    std::string names;
    for (const auto& n : RobotModel::PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown robot '" + preset_or_path + "' (presets: " + names + "; or a ROBOT.json file)");
  }
  const JsonDocument doc = ReadJsonFile(preset_or_path);
  return RobotFromJson(JsonField(doc.json, doc.file));
}

nlohmann::json RobotToJson(const RobotModel& robot) {
  nlohmann::json j;
  j["name"] = robot.name();
  j["joints"] = nlohmann::json::array();
  for (const auto& jt : robot.joints()) {
    nlohmann::json o;
    o["name"] = jt.name;
    o["translation"] = JsonArray(jt.prev_from_joint_rest.translation);
    o["rotation_matrix"] = JsonMatrix(jt.prev_from_joint_rest.rotation);
    o["axis"] = JsonArray(jt.axis);
    if (jt.type == JointType::kPrismatic) {
      o["type"] = "prismatic";
      o["zero"] = JsonNumber(jt.zero);
    } else {
      o["type"] = "revolute";
      o["zero_deg"] = JsonNumber(DegFromRad(jt.zero));
    }
    j["joints"].push_back(o);
  }
  j["last_from_wrist"] = TransformToJson(robot.last_from_wrist());
  return j;
}

IdentifyData ReadIdentifyData(const std::string& path) {
  const JsonDocument doc = ReadJsonFile(path);
  const JsonField root(doc.json, doc.file);
  root.AllowOnly({"robot", "camera", "object_points", "configurations", "initial", "pixel_sigma", "pose_sigma",
                  "truth"},
                 "identification data");
  IdentifyData d;
  IdentificationProblem& p = d.problem;
  const JsonField robot = root["robot"];
  if (robot.IsObject()) {
    p.robot = RobotFromJson(robot);
  } else {
    const std::string name = robot.NonEmptyString();
    auto preset = RobotModel::Preset(name);
    if (!preset) robot.Fail("unknown robot '" + name + "'");
    p.robot = *preset;
  }
  p.camera = CameraFromJson(root["camera"]);
  const JsonField pts = root["object_points"];
  pts.RequireArray();
  for (size_t i = 0; i < pts.Size(); ++i) p.object_points.push_back(pts[i].Vector<3>());
  const JsonField cfgs = root["configurations"];
  cfgs.RequireArray();
  if (cfgs.Size() == 0) cfgs.Fail("expected at least one configuration");
  for (size_t i = 0; i < cfgs.Size(); ++i) {
    const JsonField c = cfgs[i];
    c.AllowOnly({"joints_deg", "image_points", "cam_from_object"}, "a configuration");
    IdentificationConfiguration cfg;
    const JsonField jd = c["joints_deg"];
    const int n = p.robot.num_joints();
    jd.RequireArray();
    if (static_cast<int>(jd.Size()) != n)
      jd.Fail("expected " + std::to_string(n) + " joint values, got " + std::to_string(jd.Size()));
    const std::vector<double> qd = jd.Numbers();
    cfg.q.resize(n);
    for (int k = 0; k < n; ++k)  // prismatic joints in length units
      cfg.q[k] = p.robot.joint(k).type == JointType::kPrismatic ? qd[k] : RadFromDeg(qd[k]);
    if (auto ip = c.Find("image_points")) {
      ip->RequireArray();
      if (ip->Size() != p.object_points.size())
        ip->Fail("expected " + std::to_string(p.object_points.size()) + " entries (one per object point), got " +
                 std::to_string(ip->Size()));
      for (size_t k = 0; k < ip->Size(); ++k) {
        const JsonField u = (*ip)[k];
        if (u.IsNull()) cfg.image_points.emplace_back(std::nullopt);
        else cfg.image_points.emplace_back(u.Vector<2>());
      }
    }
    if (auto pose = c.Find("cam_from_object")) cfg.cam_from_object = TransformFromJson(*pose);
    if (cfg.image_points.empty() && !cfg.cam_from_object) c.Fail("needs 'image_points' or 'cam_from_object'");
    if (cfg.image_points.empty()) cfg.image_points.assign(p.object_points.size(), std::nullopt);
    p.configurations.push_back(std::move(cfg));
  }
  const JsonField init = root["initial"];
  init.AllowOnly({"wrist_from_cam", "base_from_object"}, "initial");
  p.wrist_from_cam = TransformFromJson(init["wrist_from_cam"]);
  p.base_from_object = TransformFromJson(init["base_from_object"]);
  if (auto s = root.Find("pixel_sigma")) {
    d.pixel_sigma = s->Number();
    if (!(d.pixel_sigma > 0)) s->Fail("must be positive");
    d.has_pixel_sigma = true;
  }
  if (auto s = root.Find("pose_sigma")) {
    d.pose_sigma = s->Number();
    if (!(d.pose_sigma > 0)) s->Fail("must be positive");
  }
  return d;
}

nlohmann::json IdentifyDataToJson(const IdentificationProblem& p, double pixel_sigma, const nlohmann::json& truth) {
  nlohmann::json j;
  j["robot"] = RobotToJson(p.robot);
  j["camera"] = CameraToJson(p.camera);
  j["object_points"] = nlohmann::json::array();
  for (const auto& x : p.object_points) j["object_points"].push_back(JsonArray(x));
  j["configurations"] = nlohmann::json::array();
  for (const auto& c : p.configurations) {
    nlohmann::json o;
    Eigen::VectorXd qd = c.q;
    for (int k = 0; k < qd.size(); ++k)
      if (p.robot.joint(k).type == JointType::kRevolute) qd[k] = DegFromRad(qd[k]);
    o["joints_deg"] = JsonArray(qd);
    if (!c.image_points.empty() && std::any_of(c.image_points.begin(), c.image_points.end(), [](auto& u) { return u.has_value(); })) {
      o["image_points"] = nlohmann::json::array();
      for (const auto& u : c.image_points) o["image_points"].push_back(u ? JsonArray(*u) : nlohmann::json(nullptr));
    }
    if (c.cam_from_object) o["cam_from_object"] = TransformToJson(*c.cam_from_object);
    j["configurations"].push_back(o);
  }
  j["initial"]["wrist_from_cam"] = TransformToJson(p.wrist_from_cam);
  j["initial"]["base_from_object"] = TransformToJson(p.base_from_object);
  j["pixel_sigma"] = pixel_sigma;
  if (!truth.is_null()) j["truth"] = truth;
  return j;
}

nlohmann::json IdentificationResultToJson(const IdentificationResult& r) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(r.status));
  j["message"] = r.message;
  auto param = [](const IdentifiedParameter& p, bool angle) {
    nlohmann::json o;
    o["name"] = p.name;
    o["identified"] = p.identified;
    const double k = angle ? 180.0 / kPi : 1.0;
    o[angle ? "value_deg" : "value"] = JsonNumber(p.value * k);
    o[angle ? "nominal_deg" : "nominal"] = JsonNumber(p.nominal * k);
    o[angle ? "sd_deg" : "sd"] = JsonNumber(p.sd * k);
    if (!p.reason.empty()) o["reason"] = p.reason;
    return o;
  };
  j["zeros"] = nlohmann::json::array();
  for (const auto& z : r.zeros) j["zeros"].push_back(param(z, true));
  j["lengths"] = nlohmann::json::array();
  for (const auto& l : r.lengths) j["lengths"].push_back(param(l, false));
  j["wrist_from_cam"] = TransformToJson(r.wrist_from_cam);
  j["base_from_object"] = TransformToJson(r.base_from_object);
  j["rms_px"] = JsonNumber(r.rms_px);
  j["sigma"] = JsonNumber(r.sigma);
  j["num_residuals"] = r.num_residuals;
  j["iterations"] = r.iterations;
  nlohmann::json obs;
  obs["num_candidates"] = r.num_candidates;
  obs["rank"] = r.rank;
  obs["singular_values"] = JsonArray(r.singular_values);
  obs["free_parameters"] = r.free_names;
  nlohmann::json not_id = nlohmann::json::array();
  for (const auto& z : r.zeros)
    if (!z.identified) not_id.push_back({{"name", z.name}, {"reason", z.reason}});
  for (const auto& l : r.lengths)
    if (!l.identified) not_id.push_back({{"name", l.name}, {"reason", l.reason}});
  obs["not_identifiable"] = not_id;
  if (r.correlation.size() > 0) obs["correlation"] = JsonMatrix(r.correlation);
  nlohmann::json info = nlohmann::json::array();
  for (size_t i = 0; i < r.information.size() && i < 10; ++i)
    info.push_back({{"configuration", r.information[i].index},
                    {"logdet_drop", JsonNumber(r.information[i].logdet_drop)},
                    {"min_singular_value_without", JsonNumber(r.information[i].min_singular_value_without)}});
  obs["most_informative_configurations"] = info;
  j["observability"] = obs;
  return j;
}

}  // namespace eyeinhand
