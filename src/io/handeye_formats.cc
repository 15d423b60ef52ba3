#include "eyeinhand/io/handeye_formats.h"

#include <cmath>
#include <cstdio>

#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

std::string G17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

void CheckFrame(const std::string& name, const char* what) {
  bool ok = !name.empty();
  for (char c : name) {
    ok &= std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '.' || c == '-';
  }
  if (!ok) {
    throw InputError(std::string(what) + " '" + name + "': a frame name is non-empty and made of "
                     "letters, digits, '_', '/', '.', '-'");
  }
}

}  // namespace

std::string_view HandEyeFormatName(HandEyeFormat format) {
  switch (format) {
    case HandEyeFormat::kRos: return "ros";
    case HandEyeFormat::kVisp: return "visp";
    case HandEyeFormat::kJson: break;
  }
  return "json";
}

std::optional<HandEyeFormat> HandEyeFormatFromName(std::string_view name) {
  for (HandEyeFormat f : {HandEyeFormat::kJson, HandEyeFormat::kRos, HandEyeFormat::kVisp}) {
    if (HandEyeFormatName(f) == name) return f;
  }
  return std::nullopt;
}

std::string DefaultParentFrame(HandEyeMount mount) {
  return mount == HandEyeMount::kEyeToHand ? "base_link" : "tool0";
}

std::optional<double> MetresPerUnit(std::string_view unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  if (unit == "um") return 1e-6;
  if (unit == "in") return 0.0254;
  return std::nullopt;
}

Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  if (std::hypot(r(0, 0), r(1, 0)) < 1e-12) {
    // Gimbal lock (pitch = +-90 deg): only roll -+ yaw is defined; yaw = 0.
    return {std::atan2(-r(1, 2), r(1, 1)), pitch, 0.0};
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

Eigen::Matrix3d RotationFromRollPitchYaw(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::string RosStaticTransformText(const Rigid3& parent_from_child, double metres_per_unit,
                                   const std::string& parent_frame, const std::string& child_frame) {
  CheckFrame(parent_frame, "parent frame");
  CheckFrame(child_frame, "child frame");
  const Eigen::Vector3d t = parent_from_child.translation * metres_per_unit;
  Eigen::Quaterniond q(parent_from_child.rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // the same rotation; w >= 0 reads better
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(parent_from_child.rotation);
  const std::string xyz = G17(t.x()) + " " + G17(t.y()) + " " + G17(t.z());
  const std::string quat = G17(q.x()) + " " + G17(q.y()) + " " + G17(q.z()) + " " + G17(q.w());
  const std::string rpys = G17(rpy.x()) + " " + G17(rpy.y()) + " " + G17(rpy.z());
  std::string s;
  s += "# " + child_frame + " in " + parent_frame + " (eyeinhand handeye): metres, quaternion x y z w\n";
  s += "# ROS 1:\n";
  s += "rosrun tf2_ros static_transform_publisher " + xyz + " " + quat + " " + parent_frame + " " +
       child_frame + "\n";
  s += "# ROS 2:\n";
  s += "ros2 run tf2_ros static_transform_publisher --x " + G17(t.x()) + " --y " + G17(t.y()) +
       " --z " + G17(t.z()) + " --qx " + G17(q.x()) + " --qy " + G17(q.y()) + " --qz " +
       G17(q.z()) + " --qw " + G17(q.w()) + " --frame-id " + parent_frame + " --child-frame-id " +
       child_frame + "\n";
  s += "# ROS 1 launch file:\n";
  s += "#   <node pkg=\"tf2_ros\" type=\"static_transform_publisher\" name=\"" + child_frame +
       "_static_tf\" args=\"" + xyz + " " + quat + " " + parent_frame + " " + child_frame + "\"/>\n";
  s += "# URDF fixed joint (rpy: R = Rz(yaw) Ry(pitch) Rx(roll)):\n";
  s += "#   <joint name=\"" + parent_frame + "_to_" + child_frame + "\" type=\"fixed\">\n";
  s += "#     <parent link=\"" + parent_frame + "\"/>\n";
  s += "#     <child link=\"" + child_frame + "\"/>\n";
  s += "#     <origin xyz=\"" + xyz + "\" rpy=\"" + rpys + "\"/>\n";
  s += "#   </joint>\n";
  return s;
}

std::string VispPoseVectorYaml(const Rigid3& parent_from_child, double metres_per_unit) {
  const Eigen::Vector3d t = parent_from_child.translation * metres_per_unit;
  const Eigen::Vector3d tu = parent_from_child.RotationVector();
  std::string s = "rows: 6\ncols: 1\ndata:\n";
  for (double x : {t.x(), t.y(), t.z(), tu.x(), tu.y(), tu.z()}) s += "  - [" + G17(x) + "]\n";
  return s;
}

}  // namespace eyeinhand
