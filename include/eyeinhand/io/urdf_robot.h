// A serial chain of a URDF robot description as a RobotModel (docs/formats.md, "URDF").
//
// The chain runs from `base_link` to `tip_link` (both named by the user: a URDF is a tree). Each
// joint's <origin> is the transform parent_link_from_joint_frame at zero, its <axis> the unit axis in
// the joint frame; the child link's frame is the joint frame moved by the joint. Fixed joints are
// folded into the next movable joint's fixed transform (or into last_from_wrist after the last
// one); revolute and continuous joints become revolute joints, prismatic joints prismatic ones.
// Floating and planar joints, and mimic joints, are refused (they are not a serial chain of one
// reading per joint). The tip link's frame is the wrist (flange) frame. URDF lengths are metres;
// `length_scale` multiplies them (1000 gives millimetres).
//
// Errors are one-line InputError "FILE: ..." naming the link or joint. Text that is not UTF-8 or
// not well-formed XML, a '%' outside comments, a link with two parent joints and links on a loop
// are refused before urdfdom parses the file (it does not check loops, its XML parser mishandles
// some malformed text, and it logs text it cannot parse as a printf format). The parser's own
// messages (urdfdom) are captured into that error, never printed.
#pragma once

#include <string>

#include "eyeinhand/robot/robot_model.h"

namespace eyeinhand {

struct UrdfChainOptions {
  std::string base_link;
  std::string tip_link;
  double length_scale = 1.0;
  bool IsValid(std::string* why = nullptr) const;
};

// Reads FILE (at most 64 MiB) and extracts the chain.
RobotModel ReadUrdfRobot(const std::string& path, const UrdfChainOptions& options);
// The same from the XML text; `file` names it in errors.
RobotModel RobotFromUrdfString(const std::string& xml, const std::string& file, const UrdfChainOptions& options);

}  // namespace eyeinhand
