#include "eyeinhand/io/urdf_robot.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include "eyeinhand/util/error.h"

namespace eyeinhand {

bool UrdfChainOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (base_link.empty()) return fail("base_link is empty");
  if (tip_link.empty()) return fail("tip_link is empty");
  if (base_link == tip_link) return fail("base_link and tip_link are the same link");
  if (!(length_scale > 0.0) || !std::isfinite(length_scale)) return fail("length_scale must be positive");
  return true;
}

namespace {

constexpr std::uintmax_t kMaxUrdfBytes = 64u << 20;

// Collects urdfdom's console messages (the library never prints); the last error goes into the
// InputError. console_bridge's handler is process-wide: parses are serialised.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && !text.empty()) last_ = text;
  }
  const std::string& last() const { return last_; }

 private:
  std::string last_;
};

std::mutex& ParseMutex() {
  static std::mutex m;
  return m;
}

Rigid3 FromUrdfPose(const urdf::Pose& p, double scale) {
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return Rigid3(q.normalized().toRotationMatrix(),
                scale * Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
}

}  // namespace

RobotModel RobotFromUrdfString(const std::string& xml, const std::string& file, const UrdfChainOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(file + ": " + why);
  urdf::ModelInterfaceSharedPtr model;
  {
    std::lock_guard<std::mutex> lock(ParseMutex());
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model)
      throw InputError(file + ": not a valid URDF" + (handler.last().empty() ? "" : ": " + OneLine(handler.last())));
  }
  const urdf::LinkConstSharedPtr tip = model->getLink(options.tip_link);
  if (!tip) throw InputError(file + ": no link '" + options.tip_link + "' (--tip-link)");
  if (!model->getLink(options.base_link)) throw InputError(file + ": no link '" + options.base_link + "' (--base-link)");
  // Walk up from the tip to the base.
  std::vector<urdf::JointConstSharedPtr> chain;
  urdf::LinkConstSharedPtr link = tip;
  while (link->name != options.base_link) {
    if (!link->parent_joint)
      throw InputError(file + ": link '" + options.base_link + "' is not an ancestor of '" + options.tip_link + "'");
    chain.push_back(link->parent_joint);
    link = link->getParent();
    if (!link) throw InputError(file + ": joint '" + chain.back()->name + "' has no parent link");
    if (chain.size() > 10000) throw InputError(file + ": the chain from the tip does not end");
  }
  std::vector<Joint> joints;
  Rigid3 pending;  // fixed transforms since the last movable joint
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const urdf::Joint& j = **it;
    const Rigid3 origin = FromUrdfPose(j.parent_to_joint_origin_transform, options.length_scale);
    if (j.type == urdf::Joint::FIXED) {
      pending = pending * origin;
      continue;
    }
    if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS && j.type != urdf::Joint::PRISMATIC)
      throw InputError(file + ": joint '" + j.name + "': only revolute, continuous, prismatic and fixed joints form a serial chain");
    if (j.mimic) throw InputError(file + ": joint '" + j.name + "' mimics '" + j.mimic->joint_name + "': not supported");
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) throw InputError(file + ": joint '" + j.name + "': zero axis");
    if (static_cast<int>(joints.size()) >= kMaxJoints)
      throw InputError(file + ": more than " + std::to_string(kMaxJoints) + " movable joints");
    Joint out;
    out.name = j.name;
    out.prev_from_joint_rest = pending * origin;
    out.axis = axis.normalized();
    out.type = j.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    joints.push_back(out);
    pending = Rigid3();
  }
  if (joints.empty())
    throw InputError(file + ": no movable joint between '" + options.base_link + "' and '" + options.tip_link + "'");
  return RobotModel(model->getName().empty() ? "urdf" : model->getName(), std::move(joints), pending);
}

RobotModel ReadUrdfRobot(const std::string& path, const UrdfChainOptions& options) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read (" + ec.message() + ")");
  if (size > kMaxUrdfBytes) throw InputError(path + ": larger than 64 MiB, not a robot description");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return RobotFromUrdfString(ss.str(), path, options);
}

}  // namespace eyeinhand
