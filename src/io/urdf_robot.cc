#include "eyeinhand/io/urdf_robot.h"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string_view>
#include <unordered_map>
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

// The first byte offset at which `text` is not UTF-8 (a lead byte and its continuation bytes, no
// overlong two-byte forms, no surrogates, nothing above U+10FFFF), or npos.
std::size_t InvalidUtf8At(std::string_view text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    const int len = c < 0x80 ? 1 : (c >= 0xc2 && c <= 0xdf) ? 2 : (c & 0xf0) == 0xe0 ? 3 : (c >= 0xf0 && c <= 0xf4) ? 4 : 0;
    if (len == 0 || i + len > n) return i;
    for (int k = 1; k < len; ++k)
      if ((b[i + k] & 0xc0) != 0x80) return i;
    if ((c == 0xe0 && b[i + 1] < 0xa0) || (c == 0xed && b[i + 1] >= 0xa0) || (c == 0xf0 && b[i + 1] < 0x90) ||
        (c == 0xf4 && b[i + 1] >= 0x90))
      return i;  // overlong, surrogate or beyond U+10FFFF
    i += len;
  }
  return std::string_view::npos;
}

// What urdfdom is not given: text that is not UTF-8 or not well-formed XML (its XML parser,
// TinyXML 1, reads past the end of the text on some such input), a link that is the child of two
// joints, or links on a loop of parents. urdfdom does not detect loops (ros/urdfdom#154), and its
// links hold their children by shared_ptr, so a loop keeps them alive after the model is dropped,
// on its own error paths too (a leak of each such file). The reason, or "".
std::string UrdfTextProblem(const std::string& xml) {
  if (const std::size_t at = InvalidUtf8At(xml); at != std::string_view::npos)
    return "not UTF-8 at byte " + std::to_string(at);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    return std::string("not well-formed XML: ") + OneLine(doc.ErrorStr());
  // urdfdom logs parts of the text it could not read through console_bridge as the printf format
  // itself: a '%' in a name, an attribute or an element's text (comments are never logged) would
  // be a conversion reading or writing through arguments that are not there.
  std::vector<const tinyxml2::XMLNode*> nodes = {&doc};
  while (!nodes.empty()) {
    const tinyxml2::XMLNode* node = nodes.back();
    nodes.pop_back();
    const tinyxml2::XMLElement* e = node->ToElement();
    const tinyxml2::XMLText* text = node->ToText();
    const auto where = [&](const std::string& what) {
      return "'%' in " + what + " (line " + std::to_string(node->GetLineNum()) +
             "): not supported (urdfdom would print it as a printf format)";
    };
    if (e && std::strchr(e->Name(), '%')) return where("the element name <" + std::string(e->Name()) + ">");
    if (e)
      for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
        if (std::strchr(a->Name(), '%') || std::strchr(a->Value(), '%'))
          return where("attribute '" + std::string(a->Name()) + "' of <" + e->Name() + ">");
    if (text && std::strchr(text->Value(), '%')) return where("the text of an element");
    if (e || node == &doc)
      for (const tinyxml2::XMLNode* c = node->FirstChild(); c; c = c->NextSibling()) nodes.push_back(c);
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return "";  // urdfdom names it
  auto link_of = [](const tinyxml2::XMLElement* joint, const char* which) -> const char* {
    const tinyxml2::XMLElement* e = joint->FirstChildElement(which);
    return e ? e->Attribute("link") : nullptr;
  };
  std::unordered_map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
  for (const tinyxml2::XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* parent = link_of(j, "parent");
    const char* child = link_of(j, "child");
    if (!parent || !child) continue;  // urdfdom names the joint
    const char* name = j->Attribute("name") ? j->Attribute("name") : "";
    const auto [it, added] = parent_of.emplace(child, std::make_pair(std::string(parent), std::string(name)));
    if (!added)
      return "link '" + std::string(child) + "' is the child of two joints ('" + it->second.second + "' and '" + name +
             "')";
  }
  // Each link has at most one parent now: a walk up from each link, marking what it passes, finds
  // every loop in O(links).
  enum Mark { kOnWalk = 1, kDone = 2 };
  std::unordered_map<std::string, int> mark;
  for (const auto& [start, unused] : parent_of) {
    std::vector<const std::string*> walk;
    for (const std::string* link = &start; link;) {
      int& m = mark[*link];
      if (m == kDone) break;
      if (m == kOnWalk) return "the links form a loop through link '" + *link + "' (a URDF is a tree)";
      m = kOnWalk;
      walk.push_back(link);
      const auto up = parent_of.find(*link);
      link = up == parent_of.end() ? nullptr : &up->second.first;
    }
    for (const std::string* l : walk) mark[*l] = kDone;
  }
  return "";
}

}  // namespace

RobotModel RobotFromUrdfString(const std::string& xml, const std::string& file, const UrdfChainOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(file + ": " + why);
  if (why = UrdfTextProblem(xml); !why.empty()) throw InputError(file + ": not a valid URDF: " + why);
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
