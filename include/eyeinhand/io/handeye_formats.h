// The hand-eye transform in other tools' formats (docs/formats.md, "Hand-eye transform for other
// tools"). Both take parent_from_child (for eye-in-hand the wrist_from_cam M_p^c of X.json) with
// its translation in the data's length unit, and `metres_per_unit` to convert (0.001 for mm): ROS
// and ViSP work in metres.
//
//   ros   a text file with the tf2 static_transform_publisher command lines (ROS 1 rosrun, ROS 2
//         ros2 run: x y z qx qy qz qw, Hamilton quaternion), the ROS 1 launch <node>, and a URDF
//         fixed <joint> with origin xyz and rpy (R = Rz(yaw) Ry(pitch) Rx(roll), fixed axes).
//   visp  vpPoseVector YAML: rows 6, cols 1, data [tx ty tz tux tuy tuz] (metres, theta u in rad).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>

#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/handeye/handeye.h"

namespace eyeinhand {

enum class HandEyeFormat { kJson, kRos, kVisp };
std::string_view HandEyeFormatName(HandEyeFormat format);  // "json", "ros", "visp"
std::optional<HandEyeFormat> HandEyeFormatFromName(std::string_view name);

// Roll, pitch, yaw (URDF rpy) of a rotation: R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2].
Eigen::Vector3d RollPitchYawFromRotation(const Eigen::Matrix3d& r);
Eigen::Matrix3d RotationFromRollPitchYaw(const Eigen::Vector3d& rpy);

// Frame names must be non-empty and made of [A-Za-z0-9_/.-] (InputError otherwise).
std::string RosStaticTransformText(const Rigid3& parent_from_child, double metres_per_unit,
                                   const std::string& parent_frame, const std::string& child_frame);
std::string VispPoseVectorYaml(const Rigid3& parent_from_child, double metres_per_unit);

// Parent frame of the hand-eye transform when none is named: the flange "tool0" eye-in-hand
// (wrist_from_cam), the robot base "base_link" eye-to-hand (base_from_cam).
std::string DefaultParentFrame(HandEyeMount mount);

// Metres per unit for "m", "cm", "mm", "um", "in"; nullopt otherwise.
std::optional<double> MetresPerUnit(std::string_view unit);

}  // namespace eyeinhand
