// eyeinhand robot fk|ik: forward kinematics of a serial arm, inverse kinematics of a 6R arm (RR-0994 (2.1)); docs/cli.md.
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "command.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/robot_json.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "robot_cli_util.h"

namespace eyeinhand::cli {
namespace {

struct RobotArgs {
  RobotSource source;
  std::string joints;
  std::string pose;
  bool frames = false;
  bool jacobian = false;
  std::string format = "text";
};

// Revolute readings in degrees, prismatic ones in length units.
nlohmann::json Deg(const RobotModel& robot, const JointValues& q) {
  JointValues d = q;
  for (int i = 0; i < d.size(); ++i)
    if (robot.joint(i).type == JointType::kRevolute) d[i] = DegFromRad(d[i]);
  return JsonArray(d);
}

int RunFk(const RobotArgs& a) {
  const RobotModel robot = LoadRobotSource(a.source);
  if (a.joints.empty()) throw CommandError{kExitBadInput, "--joints-deg is required"};
  const int n = robot.num_joints();
  const std::vector<double> v = ParseNumberList(a.joints, n, "--joints-deg");
  JointValues q(n);
  for (int i = 0; i < n; ++i) q[i] = robot.joint(i).type == JointType::kRevolute ? RadFromDeg(v[i]) : v[i];
  const Rigid3 m = robot.BaseFromWrist(q);
  nlohmann::json j;
  j["robot"] = robot.name();
  j["joints_deg"] = Deg(robot, q);
  j["base_from_wrist"] = TransformToJson(m);
  if (a.frames) {
    JointFrames f;
    robot.Frames(q, &f);
    j["frames"] = nlohmann::json::array();
    for (int i = 1; i <= n; ++i) j["frames"].push_back(TransformToJson(f[i]));
  }
  if (a.jacobian) j["jacobian"] = JsonMatrix(robot.GeometricJacobian(q));
  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::cout << "robot " << robot.name() << " (" << n << " joints)\nbase_from_wrist (M_0^" << n << "):\n"
              << m.ToMatrix() << "\n";
    std::cout << "translation " << m.translation.transpose() << "\nrotation_vector_deg "
              << (VectorFromRotation(m.rotation) * 180.0 / kPi).transpose() << "\n";
  }
  return kExitOk;
}

int RunIk(const RobotArgs& a) {
  const RobotModel robot = LoadRobotSource(a.source);
  if (a.pose.empty()) throw CommandError{kExitBadInput, "--pose is required (x,y,z,rx_deg,ry_deg,rz_deg)"};
  const std::vector<double> v = ParseNumberList(a.pose, 6, "--pose");
  const Rigid3 target = Rigid3::FromRotationVector(
      Eigen::Vector3d(RadFromDeg(v[3]), RadFromDeg(v[4]), RadFromDeg(v[5])), Eigen::Vector3d(v[0], v[1], v[2]));
  const InverseKinematicsResult ik = InverseKinematics::Create(robot);
  if (!ik.IsUsable()) throw CommandError{kExitBadInput, a.source.robot + ": no closed-form inverse: " + ik.message};
  const IkResult r = ik.solver->Solve(target);
  if (r.status != Status::kOk)
    throw CommandError{r.status == Status::kInvalidInput ? kExitBadInput : kExitFailed,
                       "pose " + a.pose + " " + std::string(StatusName(r.status)) + ": " + r.message};
  nlohmann::json j;
  j["robot"] = robot.name();
  j["status"] = "ok";
  j["target"] = TransformToJson(target);
  j["solutions"] = nlohmann::json::array();
  for (int k = 0; k < r.num_solutions; ++k) {
    const IkSolution& s = r.solutions[k];
    const Rigid3 back = robot.BaseFromWrist(s.q);
    j["solutions"].push_back({{"configuration", s.configuration.Label()},
                              {"joints_deg", Deg(robot, s.q)},
                              {"shoulder_singular", s.shoulder_singular},
                              {"elbow_singular", s.elbow_singular},
                              {"wrist_singular", s.wrist_singular},
                              {"fk_error_mm", JsonNumber(TranslationDistance(back, target))},
                              {"fk_error_deg", JsonNumber(DegFromRad(RotationDistance(back, target)))}});
  }
  if (a.format == "json") {
    PrintJson(j);
  } else {
    std::cout << r.num_solutions << " solutions for " << robot.name() << "\n";
    for (const auto& s : j["solutions"]) {
      std::cout << s["configuration"].get<std::string>() << ":";
      for (const auto& x : s["joints_deg"]) std::cout << " " << x.get<double>();
      std::cout << "\n";
    }
  }
  return kExitOk;
}

Command MakeRobotCommand() {
  return {"robot", "Forward kinematics of a serial arm (presets, ROBOT.json or URDF); inverse kinematics of 6R arms",
          [](CLI::App& sub) -> std::function<int()> {
            auto a = std::make_shared<RobotArgs>();
            sub.require_subcommand(1);
            CLI::App* fk = sub.add_subcommand("fk", "Forward kinematics: base_from_wrist (M_0^6) at joint readings");
            CLI::App* ik = sub.add_subcommand("ik", "Inverse kinematics: all solutions (up to 8) with configuration labels");
            for (CLI::App* s : {fk, ik}) {
              s->add_option("--robot", a->source.robot, "Preset (aid-v5, kuka-kr6-r900, franka-panda), ROBOT.json or FILE.urdf")
                  ->capture_default_str();
              s->add_option("--base-link", a->source.base_link, "URDF: the chain's base link");
              s->add_option("--tip-link", a->source.tip_link, "URDF: the chain's tip (wrist/flange) link");
              s->add_option("--urdf-scale", a->source.urdf_scale, "URDF: multiply lengths (metres) by this, e.g. 1000 for mm")
                  ->capture_default_str();
              AddFormatOption(*s, &a->format);
            }
            fk->add_option("--joints-deg", a->joints,
                           "One reading per joint, comma-separated: degrees (revolute), length units (prismatic)")
                ->required();
            fk->add_flag("--frames", a->frames, "Also print base_from_joint_i for every joint");
            fk->add_flag("--jacobian", a->jacobian, "Also print the 6 x n geometric Jacobian (v; omega)");
            ik->add_option("--pose", a->pose,
                           "Wanted base_from_wrist: x,y,z (mm),rx,ry,rz (rotation vector, deg); 6R arms only")
                ->required();
            return [a, fk] { return fk->parsed() ? RunFk(*a) : RunIk(*a); };
          }};
}

EYEINHAND_REGISTER_COMMAND(kRobotRegistered, MakeRobotCommand());

}  // namespace
}  // namespace eyeinhand::cli
