// Helpers shared by the robot commands (cmd_robot.cc, cmd_zeros.cc, cmd_identify.cc).
#pragma once

#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/io/urdf_robot.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand::cli {

// "a,b,c" -> n finite numbers (n = 0: any count); CommandError(kExitBadInput) naming the option.
inline std::vector<double> ParseNumberList(const std::string& text, size_t n, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    double v = 0.0;
    const char* end = item.data() + item.size();
    const auto [ptr, ec] = std::from_chars(item.data(), end, v);
    if (item.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
      throw CommandError{kExitBadInput, option + ": '" + item + "' is not a finite number"};
    out.push_back(v);
  }
  if (n > 0 && out.size() != n)
    throw CommandError{kExitBadInput, option + ": expected " + std::to_string(n) + " comma-separated numbers, got " +
                                          std::to_string(out.size())};
  return out;
}

// --robot NAME|ROBOT.json|FILE.urdf; a URDF needs the chain's ends (--base-link, --tip-link) and
// its lengths may be scaled (--urdf-scale 1000: metres -> millimetres).
struct RobotSource {
  std::string robot = "aid-v5";
  std::string base_link, tip_link;
  double urdf_scale = 1.0;
};

inline bool IsUrdfPath(const std::string& robot) {
  return robot.size() > 5 && robot.compare(robot.size() - 5, 5, ".urdf") == 0;
}

RobotModel LoadRobotOption(const std::string& robot);

inline RobotModel LoadRobotSource(const RobotSource& s) {
  if (!IsUrdfPath(s.robot)) {
    if (!s.base_link.empty() || !s.tip_link.empty())
      throw CommandError{kExitBadInput, "--base-link/--tip-link apply to a .urdf --robot only"};
    return LoadRobotOption(s.robot);
  }
  UrdfChainOptions o;
  o.base_link = s.base_link;
  o.tip_link = s.tip_link;
  o.length_scale = s.urdf_scale;
  if (o.base_link.empty() || o.tip_link.empty())
    throw CommandError{kExitBadInput, s.robot + ": a URDF needs --base-link and --tip-link (the chain's ends)"};
  return ReadUrdfRobot(s.robot, o);
}

inline RobotModel LoadRobotOption(const std::string& robot) {
  try {
    return ReadRobot(robot);
  } catch (const InvalidArgument& e) {
    throw CommandError{kExitBadInput, robot + ": " + e.what()};
  }
}

}  // namespace eyeinhand::cli
