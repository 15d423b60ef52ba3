#include "eyeinhand/io/urdf_robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {
namespace {

// tests/data/panda_on_rail.urdf: the Panda written from Franka's published modified-DH table
// (per-joint <origin> = Rx(alpha) Tx(a) Tz(d)), on a prismatic rail along x, with a fixed flange,
// a hand (rotated -45 deg) and its TCP, and a finger joint on a branch.
const std::string kPandaUrdf = std::string(EYEINHAND_TEST_DATA_DIR) + "/panda_on_rail.urdf";

UrdfChainOptions Chain(const std::string& base, const std::string& tip, double scale = 1000.0) {
  UrdfChainOptions o;
  o.base_link = base;
  o.tip_link = tip;
  o.length_scale = scale;
  return o;
}

JointValues RandomPandaJoints(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.8, 2.8);
  JointValues q(7);
  for (int i = 0; i < 7; ++i) q[i] = u(rng);
  return q;
}

TEST(Urdf, PandaChainMatchesTheModifiedDhPreset) {
  const RobotModel urdf = ReadUrdfRobot(kPandaUrdf, Chain("panda_link0", "panda_link8"));
  const RobotModel preset = RobotModel::FrankaPanda();
  ASSERT_EQ(urdf.num_joints(), 7);
  EXPECT_EQ(urdf.joint(0).name, "panda_joint1");
  std::mt19937 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    const JointValues q = RandomPandaJoints(rng);
    // The URDF's rpy/xyz are printed to 1e-10 (m, rad): 1e-10 * 1000 mm per joint.
    EXPECT_LT((urdf.BaseFromWrist(q).ToMatrix() - preset.BaseFromWrist(q).ToMatrix()).norm(), 1e-6);
    EXPECT_LT((urdf.GeometricJacobian(q) - preset.GeometricJacobian(q)).norm(), 1e-6);
  }
}

TEST(Urdf, FixedJointsFoldAndPrismaticRailAddsAJoint) {
  // world -> tcp: rail (prismatic), 7 revolute joints, then flange, hand and TCP folded into
  // last_from_wrist = Tz(107) Rz(-45 deg) Tz(103.4).
  const RobotModel urdf = ReadUrdfRobot(kPandaUrdf, Chain("world", "panda_hand_tcp"));
  ASSERT_EQ(urdf.num_joints(), 8);
  EXPECT_EQ(urdf.joint(0).type, JointType::kPrismatic);
  const RobotModel preset = RobotModel::FrankaPanda();
  const Rigid3 hand_tcp(AxisRotation(Eigen::Vector3d::UnitZ(), -kPi / 4), Eigen::Vector3d(0, 0, 103.4));
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const JointValues q7 = RandomPandaJoints(rng);
    JointValues q(8);
    q << 250.0 * (trial - 10) / 10.0, q7;  // rail reading in mm (length_scale 1000)
    const Rigid3 expected = Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(q[0], 0, 0)) *
                            preset.BaseFromWrist(q7) * hand_tcp;
    EXPECT_LT((urdf.BaseFromWrist(q).ToMatrix() - expected.ToMatrix()).norm(), 1e-6);
  }
}

TEST(Urdf, LengthScaleIsApplied) {
  const RobotModel m = ReadUrdfRobot(kPandaUrdf, Chain("panda_link0", "panda_link8", 1.0));
  const Rigid3 zero = m.BaseFromWrist(JointValues::Zero(7));
  EXPECT_LT((zero.translation - Eigen::Vector3d(0.088, 0, 0.926)).norm(), 1e-12);
}

std::string Error(const std::string& xml, const UrdfChainOptions& o) {
  try {
    RobotFromUrdfString(xml, "r.urdf", o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Urdf, ErrorsNameTheLinkOrJoint) {
  const std::string two = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="floating"><parent link="b"/><child link="c"/></joint></robot>)";
  EXPECT_NE(Error(two, Chain("a", "x")).find("no link 'x' (--tip-link)"), std::string::npos);
  EXPECT_NE(Error(two, Chain("y", "b")).find("no link 'y' (--base-link)"), std::string::npos);
  EXPECT_NE(Error(two, Chain("b", "a")).find("'b' is not an ancestor of 'a'"), std::string::npos);
  EXPECT_NE(Error(two, Chain("a", "c")).find("joint 'j2'"), std::string::npos);
  EXPECT_NE(Error(two, Chain("a", "a")).find("same link"), std::string::npos);
  const std::string bad = Error("<robot name='r'><link name='a'/><joint name='j'/></robot>", Chain("a", "b"));
  EXPECT_EQ(bad.rfind("r.urdf: not a valid URDF", 0), 0u) << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos);
  EXPECT_THROW(ReadUrdfRobot("/no/such/file.urdf", Chain("a", "b")), InputError);
  // Links on a loop, or a link with two parents: refused before urdfdom, whose links would keep
  // each other alive (the sanitizer build's leak check covers that).
  const std::string loop = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="t"/>
    <joint name="j1" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="c"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j3" type="fixed"><parent link="a"/><child link="t"/></joint></robot>)";
  EXPECT_NE(Error(loop, Chain("a", "t")).find("the links form a loop through link '"), std::string::npos)
      << Error(loop, Chain("a", "t"));
  const std::string two_parents = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="fixed"><parent link="a"/><child link="c"/></joint>
    <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint></robot>)";
  EXPECT_NE(Error(two_parents, Chain("a", "c")).find("link 'c' is the child of two joints ('j1' and 'j2')"),
            std::string::npos)
      << Error(two_parents, Chain("a", "c"));
  // What urdfdom's XML parser must not see (it read past the end of a fuzzed file ending in lone
  // UTF-8 lead bytes): text that is not UTF-8, or not well-formed.
  const std::string valid = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)";
  EXPECT_EQ(Error(valid, Chain("a", "b")), "");
  EXPECT_NE(Error(valid + "\n\xe8\xe8", Chain("a", "b")).find("r.urdf: not a valid URDF: not UTF-8 at byte"),
            std::string::npos);
  EXPECT_EQ(Error("<!-- caf\xc3\xa9 -->" + valid, Chain("a", "b")), "");  // UTF-8 is fine
  EXPECT_NE(Error(valid.substr(0, valid.size() - 3), Chain("a", "b")).find("not well-formed XML"), std::string::npos);
  // urdfdom prints what it cannot parse as a printf format (fuzz_text_urdf: a SEGV writing through
  // "%n" in an rpy it could not read): a '%' outside comments is refused before it, one in a
  // comment is harmless.
  std::string percent = valid;
  percent.replace(percent.find("<axis"), 5, "<origin rpy=\"0 %n 0\"/><axis");
  EXPECT_NE(Error(percent, Chain("a", "b")).find("'%' in attribute 'rpy' of <origin> (line 2): not supported"),
            std::string::npos)
      << Error(percent, Chain("a", "b"));
  std::string percent_name = valid;
  percent_name.replace(percent_name.find("name=\"j1\""), 9, "name=\"j%s\"");
  EXPECT_NE(Error(percent_name, Chain("a", "b")).find("'%' in attribute 'name' of <joint>"), std::string::npos);
  EXPECT_EQ(Error("<!-- 50% scale -->" + valid, Chain("a", "b")), "");
  const std::string fixed_only = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)";
  EXPECT_NE(Error(fixed_only, Chain("a", "b")).find("no movable joint"), std::string::npos);
}

}  // namespace
}  // namespace eyeinhand
