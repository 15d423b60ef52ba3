#include "eyeinhand/io/pose_formats.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

namespace {

constexpr std::uintmax_t kMaxPoseFileBytes = 512u << 20;

Eigen::Matrix3d CheckedRotation(const JsonField& f, const Eigen::Matrix3d& r) {
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-4 || r.determinant() < 0)
    f.Fail("not a rotation (orthonormal to 1e-4, det +1)");
  return ProjectToSO3(r);
}

Eigen::Matrix3d QuaternionRotation(double w, double x, double y, double z, const std::string& what,
                                   const std::function<void(const std::string&)>& fail) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double n = q.norm();
  if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3)
    fail(what + " is not a unit quaternion (norm " + std::to_string(n) + ")");
  return q.normalized().toRotationMatrix();
}

void CheckFileSize(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read (" + ec.message() + ")");
  if (size > kMaxPoseFileBytes) throw InputError(path + ": larger than 512 MiB");
}

}  // namespace

Rigid3 PoseObjectFromJson(const JsonField& f) {
  f.RequireObject();
  static const char* kRotations[] = {"matrix", "rotation_matrix", "rotation_vector", "rotation_vector_deg",
                                     "quaternion_xyzw", "quaternion_wxyz"};
  int found = 0;
  for (const std::string& k : f.Keys()) {
    bool known = k == "translation";
    for (const char* r : kRotations) {
      if (k == r) {
        known = true;
        ++found;
      }
    }
    if (!known)
      f.Fail("unknown key '" + k +
             "' (a pose has 'translation' and one of matrix, rotation_matrix, rotation_vector, rotation_vector_deg, "
             "quaternion_xyzw, quaternion_wxyz)");
  }
  if (found != 1)
    f.Fail(found == 0 ? "no rotation (one of matrix, rotation_matrix, rotation_vector, rotation_vector_deg, "
                        "quaternion_xyzw, quaternion_wxyz)"
                      : "more than one rotation field");
  if (auto m = f.Find("matrix")) {
    if (f.Has("translation")) m->Fail("a 4x4 'matrix' holds the translation: no 'translation' beside it");
    const Eigen::MatrixXd mm = m->Matrix(4, 4);
    if ((mm.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) m->Fail("the last row must be 0 0 0 1");
    return Rigid3(CheckedRotation(*m, mm.topLeftCorner<3, 3>()), mm.topRightCorner<3, 1>());
  }
  const JsonField t = f["translation"];
  const Eigen::Vector3d translation = t.Vector<3>();
  auto fail_at = [](const JsonField& g) { return [g](const std::string& m) { g.Fail(m); }; };
  if (auto r = f.Find("rotation_matrix")) return Rigid3(CheckedRotation(*r, r->Matrix(3, 3)), translation);
  if (auto r = f.Find("rotation_vector")) return Rigid3(RotationFromVector(r->Vector<3>()), translation);
  if (auto r = f.Find("rotation_vector_deg"))
    return Rigid3(RotationFromVector(r->Vector<3>() * (kPi / 180.0)), translation);
  if (auto r = f.Find("quaternion_xyzw")) {
    const Eigen::Vector4d q = r->Vector<4>();
    return Rigid3(QuaternionRotation(q[3], q[0], q[1], q[2], "the value", fail_at(*r)), translation);
  }
  const JsonField r = f["quaternion_wxyz"];
  const Eigen::Vector4d q = r.Vector<4>();
  return Rigid3(QuaternionRotation(q[0], q[1], q[2], q[3], "the value", fail_at(r)), translation);
}

Rigid3 ReadVispPoseYaml(const std::string& path, double scale) {
  CheckFileSize(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (!root.IsMap()) throw InputError(path + ": expected a vpPoseVector map (rows, cols, data)");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>("");
    if (k != "rows" && k != "cols" && k != "data")
      throw InputError(path + ": field '" + k + "': unknown key (a vpPoseVector has rows, cols, data)");
  }
  auto integer = [&](const char* key) {
    if (!root[key]) throw InputError(path + ": missing '" + key + "'");
    try {
      return root[key].as<int>();
    } catch (const YAML::Exception&) {
      throw InputError(path + ": field '" + key + "': expected an integer");
    }
  };
  if (integer("rows") != 6 || integer("cols") != 1)
    throw InputError(path + ": a vpPoseVector has rows: 6, cols: 1");
  const YAML::Node data = root["data"];
  if (!data || !data.IsSequence() || data.size() != 6)
    throw InputError(path + ": field 'data': expected 6 entries [tx], [ty], [tz], [tux], [tuy], [tuz]");
  double v[6];
  for (int i = 0; i < 6; ++i) {
    const YAML::Node e = data[i];
    const YAML::Node x = e.IsSequence() && e.size() == 1 ? e[0] : e;
    try {
      v[i] = x.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(path + ": field 'data[" + std::to_string(i) + "]': expected a number");
    }
    if (!std::isfinite(v[i])) throw InputError(path + ": field 'data[" + std::to_string(i) + "]': not finite");
  }
  return Rigid3::FromRotationVector(Eigen::Vector3d(v[3], v[4], v[5]), scale * Eigen::Vector3d(v[0], v[1], v[2]));
}

PoseStream ReadPoseStream(const std::string& path, PoseStreamFormat format, double scale, bool allow_header) {
  CheckFileSize(path);
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  PoseStream out;
  std::string line;
  int line_no = 0;
  bool seen_data = false, header_seen = false;
  std::vector<int> lines;  // of each pose
  const char sep = format == PoseStreamFormat::kCsv ? ',' : ' ';
  auto fail = [&](const std::string& m) { throw InputError(path + ": line " + std::to_string(line_no) + ": " + m); };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    // Split into fields.
    std::vector<std::string> fields;
    if (format == PoseStreamFormat::kCsv) {
      std::stringstream ss(line);
      std::string item;
      while (std::getline(ss, item, sep)) fields.push_back(item);
    } else {
      std::stringstream ss(line);
      std::string item;
      while (ss >> item) fields.push_back(item);
    }
    double v[8];
    bool numeric = fields.size() == 8;
    for (size_t i = 0; numeric && i < 8; ++i) {
      std::string s = fields[i];
      const size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
      s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v[i]);
      numeric = !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
    }
    if (!numeric) {
      if (!seen_data && allow_header && !header_seen) {  // the first line may name the columns
        header_seen = true;
        continue;
      }
      fail(fields.size() != 8 ? "expected 8 values (t x y z qx qy qz qw), got " + std::to_string(fields.size())
                              : "expected 8 numbers (t x y z qx qy qz qw)");
    }
    seen_data = true;
    header_seen = true;
    for (double x : v)
      if (!std::isfinite(x)) fail("not a finite number");
    StampedPose p;
    p.time = v[0];
    p.pose.rotation = QuaternionRotation(v[7], v[4], v[5], v[6], "qx qy qz qw", fail);
    p.pose.translation = scale * Eigen::Vector3d(v[1], v[2], v[3]);
    if (!out.poses.empty() && p.time <= out.poses.back().time) ++out.out_of_order;
    out.poses.push_back(p);
    lines.push_back(line_no);
  }
  // Time order (stable: among equal times the file's order), then repeats dropped.
  std::vector<size_t> order(out.poses.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return out.poses[x].time < out.poses[y].time; });
  std::vector<StampedPose> sorted;
  sorted.reserve(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const StampedPose& p = out.poses[order[k]];
    if (!sorted.empty() && sorted.back().time == p.time) {
      if ((p.pose.ToMatrix() - sorted.back().pose.ToMatrix()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, scale))
        throw InputError(path + ": line " + std::to_string(lines[order[k]]) + ": repeats time " +
                         std::to_string(p.time) + " with another pose");
      ++out.duplicates_dropped;
      continue;
    }
    sorted.push_back(p);
  }
  out.poses = std::move(sorted);
  if (out.poses.size() < 2) throw InputError(path + ": expected at least 2 poses, got " + std::to_string(out.poses.size()));
  return out;
}

namespace {

// "dir/pose_%d.yaml" -> the existing files for i = first, first + 1, ... (first 0 or 1).
std::vector<std::string> NumberedFiles(const std::string& pattern, const std::string& option) {
  const size_t at = pattern.find("%d");
  if (at == std::string::npos || pattern.find("%d", at + 1) != std::string::npos)
    throw InputError(option + ": expected a file pattern with one %d (e.g. dir/pose_fPe_%d.yaml), got '" + pattern + "'");
  auto name = [&](int i) { return pattern.substr(0, at) + std::to_string(i) + pattern.substr(at + 2); };
  auto exists = [](const std::string& f) {
    std::error_code ec;  // the throwing overload fails on a name too long for the system
    return std::filesystem::exists(f, ec);
  };
  int i = exists(name(0)) ? 0 : 1;
  std::vector<std::string> out;
  for (; exists(name(i)) && out.size() < 100000; ++i) out.push_back(name(i));
  if (out.empty()) throw InputError(option + ": no file matches '" + pattern + "' (tried " + name(1) + ")");
  return out;
}

}  // namespace

HandEyeData ReadPoseInput(const PoseInputOptions& o, PoseInputReport* report) {
  if (!(o.scale > 0.0) || !std::isfinite(o.scale)) throw InputError("--poses-scale: must be positive");
  HandEyeData data;
  PoseInputReport rep;
  auto add = [&](const Rigid3& base_from_wrist, const Rigid3& cam_from_object) {
    HandEyePose p;
    p.name = "pose" + std::to_string(data.poses.size());
    p.base_from_wrist = base_from_wrist;
    p.cam_from_object = cam_from_object;
    data.poses.push_back(p);
  };
  if (o.format == "visp") {
    if (o.robot_poses.empty() || o.camera_poses.empty())
      throw InputError("--poses-format visp needs --robot-poses and --camera-poses (file patterns with %d)");
    const auto robot = NumberedFiles(o.robot_poses, "--robot-poses");
    const auto camera = NumberedFiles(o.camera_poses, "--camera-poses");
    if (robot.size() != camera.size())
      throw InputError("--robot-poses: " + std::to_string(robot.size()) + " files but --camera-poses: " +
                       std::to_string(camera.size()));
    for (size_t i = 0; i < robot.size(); ++i) add(ReadVispPoseYaml(robot[i], o.scale), ReadVispPoseYaml(camera[i], o.scale));
  } else if (o.format == "moveit") {
    if (o.poses.empty()) throw InputError("--poses-format moveit needs --poses pose_samples.json");
    for (const auto& [base_from_wrist, cam_from_object] : ReadMoveitPoseSamples(o.poses, o.scale))
      add(base_from_wrist, cam_from_object);
  } else if (o.format == "csv" || o.format == "tum") {
    if (o.robot_poses.empty() || o.camera_poses.empty())
      throw InputError("--poses-format " + o.format + " needs --robot-poses and --camera-poses (pose streams)");
    if (!(o.max_gap > 0.0)) throw InputError("--max-gap: must be positive");
    if (o.max_poses < 3) throw InputError("--max-poses: must be >= 3");
    const PoseStreamFormat f = o.format == "csv" ? PoseStreamFormat::kCsv : PoseStreamFormat::kTum;
    const PoseStream robot = ReadPoseStream(o.robot_poses, f, o.scale);
    PoseStream camera = ReadPoseStream(o.camera_poses, f, o.scale);
    if (o.camera_stream_is_object_from_cam)
      for (StampedPose& p : camera.poses) p.pose = p.pose.Inverse();
    if (o.time_offset == "auto") {
      TimeOffsetOptions to;
      to.max_gap = std::max(o.max_gap, to.max_gap);
      const TimeOffsetResult t = EstimateTimeOffset(robot.poses, camera.poses, to);
      if (t.status != Status::kOk) throw InputError("--time-offset auto: " + t.message);
      rep.time_offset = t.offset;
      rep.offset_correlation = t.correlation;
      rep.estimated = true;
    } else {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(o.time_offset.data(), o.time_offset.data() + o.time_offset.size(), v);
      if (o.time_offset.empty() || ec != std::errc() || ptr != o.time_offset.data() + o.time_offset.size() ||
          !std::isfinite(v))
        throw InputError("--time-offset: expected 'auto' or seconds, got '" + o.time_offset + "'");
      rep.time_offset = v;
    }
    const auto pairs = AlignPoseStreams(robot.poses, camera.poses, rep.time_offset, o.max_gap);
    rep.pairs_aligned = static_cast<int>(pairs.size());
    if (pairs.size() < 3)
      throw InputError(o.camera_poses + ": only " + std::to_string(pairs.size()) +
                       " camera poses fall within the robot stream (time offset " + std::to_string(rep.time_offset) +
                       " s, max gap " + std::to_string(o.max_gap) + " s)");
    const size_t n = std::min(pairs.size(), static_cast<size_t>(o.max_poses));
    for (size_t i = 0; i < n; ++i) {
      const size_t k = n == 1 ? 0 : i * (pairs.size() - 1) / (n - 1);
      add(pairs[k].first, pairs[k].second);
    }
  } else {
    throw InputError("--poses-format: expected visp, moveit, csv or tum, got '" + o.format + "'");
  }
  if (report) *report = rep;
  return data;
}

}  // namespace eyeinhand
