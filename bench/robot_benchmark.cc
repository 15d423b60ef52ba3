// Robot kinematics, one joint-zero procedure and the general identification (RR-0994 ch. 2), with
// Orocos KDL side by side on the same arm when installed (EYEINHAND_HAVE_KDL). Goals:
// fk < 200 ns, all IK solutions < 2 us, identification with 50 configurations < 20 ms.
// Run: build/bench/robot_benchmark  (prints Google Benchmark figures, then a ratio table).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <ctime>
#include <random>

#include "bench_main.h"
#include "eyeinhand/robot/identification.h"
#include "eyeinhand/robot/inverse_kinematics.h"
#include "eyeinhand/robot/joint_zeros.h"
#include "eyeinhand/sim/robot_cell.h"

#ifdef EYEINHAND_HAVE_KDL
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#endif

namespace eyeinhand {
namespace {

std::vector<JointVector> RandomJoints(int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<JointVector> qs(n);
  for (auto& q : qs)
    for (int i = 0; i < kNumJoints; ++i) q[i] = u(rng);
  return qs;
}

void BM_Fk(benchmark::State& state) {
  const RobotModel robot = RobotModel::AidV5();
  const auto qs = RandomJoints(256);
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(robot.BaseFromWrist(qs[k++ & 255]));
}
BENCHMARK(BM_Fk);

void BM_IkAllSolutions(benchmark::State& state) {
  const RobotModel robot = RobotModel::AidV5();
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  std::vector<Rigid3> poses;
  for (const auto& q : RandomJoints(256)) poses.push_back(robot.BaseFromWrist(q));
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(ik.Solve(poses[k++ & 255]));
}
BENCHMARK(BM_IkAllSolutions);

void BM_ProcedureQ5(benchmark::State& state) {
  for (auto _ : state) {
    SimulatedRobotCell cell(RobotCellOptions{});
    benchmark::DoNotOptimize(FindZeroQ5(cell, cell.nominal(), cell.nominal().Zeros(), JointZeroOptions{}));
  }
}
BENCHMARK(BM_ProcedureQ5)->Unit(benchmark::kMicrosecond);

void BM_Identify50(benchmark::State& state) {
  RobotCellOptions o;
  o.noise_sigma_px = 0.2;
  SimulatedRobotCell cell(o);
  const IdentificationProblem p = SimulateIdentificationProblem(cell, 50, 7);
  IdentificationOptions io;
  io.pixel_sigma = 0.2;
  for (auto _ : state) benchmark::DoNotOptimize(IdentifyKinematics(p, io));
}
BENCHMARK(BM_Identify50)->Unit(benchmark::kMillisecond);

#ifdef EYEINHAND_HAVE_KDL
KDL::Frame ToKdl(const Rigid3& t) {
  const auto& r = t.rotation;
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation.x(), t.translation.y(), t.translation.z()));
}

// The same chain: segment i = motion along joint i's axis (rotation or translation), then joint
// i+1's fixed transform. Zeros must be 0 (KDL has no joint offsets here).
KDL::Chain KdlChain(const RobotModel& robot) {
  KDL::Chain chain;
  const int n = robot.num_joints();
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), ToKdl(robot.joint(0).prev_from_joint_rest)));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d a = robot.joint(i).axis;
    const Rigid3 next = i + 1 < n ? robot.joint(i + 1).prev_from_joint_rest : robot.last_from_wrist();
    const auto type = robot.joint(i).type == JointType::kPrismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), KDL::Vector(a.x(), a.y(), a.z()), type), ToKdl(next)));
  }
  return chain;
}

// The Panda on a prismatic rail (8 joints, one prismatic along a general axis): the n-joint case.
RobotModel PandaOnRail() {
  std::vector<Joint> j = RobotModel::FrankaPanda().joints();
  Joint rail;
  rail.name = "rail";
  rail.type = JointType::kPrismatic;
  rail.axis = Eigen::Vector3d(1, 0.5, -0.2).normalized();
  j.insert(j.begin(), rail);
  return RobotModel("panda-on-rail", j, RobotModel::FrankaPanda().last_from_wrist());
}

std::vector<JointValues> RandomReadings(const RobotModel& robot, int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<JointValues> qs(count, JointValues(robot.num_joints()));
  for (auto& q : qs)
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng) * (robot.joint(i).type == JointType::kPrismatic ? 500.0 : 2.8);
  return qs;
}

// n-joint forward kinematics and 6 x n Jacobian, ours and KDL's, on the Panda (arg 0) and the
// Panda on a rail (arg 1).
RobotModel NJointArm(int which) { return which == 0 ? RobotModel::FrankaPanda() : PandaOnRail(); }

template <typename Call>
void RunNJoint(benchmark::State& state, Call call) {
  const RobotModel robot = NJointArm(static_cast<int>(state.range(0)));
  const auto qs = RandomReadings(robot, 256);
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(call(robot, qs[k++ & 255]));
  state.SetLabel(robot.name());
}
void BM_FkNJoint(benchmark::State& state) {
  RunNJoint(state, [](const RobotModel& r, const JointValues& q) { return r.BaseFromWrist(q); });
}
BENCHMARK(BM_FkNJoint)->Arg(0)->Arg(1);
void BM_JacobianNJoint(benchmark::State& state) {
  RunNJoint(state, [](const RobotModel& r, const JointValues& q) { return r.GeometricJacobian(q); });
}
BENCHMARK(BM_JacobianNJoint)->Arg(0)->Arg(1);

// KDL's solver of type Solver, called as call(solver, q, out) with an Out sized for the arm.
template <typename Solver, typename Out, typename Call>
void RunKdlNJoint(benchmark::State& state, Call call) {
  const RobotModel robot = NJointArm(static_cast<int>(state.range(0)));
  const KDL::Chain chain = KdlChain(robot);
  Solver solver(chain);
  const auto qs = RandomReadings(robot, 256);
  std::vector<KDL::JntArray> jq(256, KDL::JntArray(robot.num_joints()));
  for (int k = 0; k < 256; ++k) jq[k].data = qs[k];
  Out out(robot.num_joints());
  size_t k = 0;
  for (auto _ : state) {
    call(solver, jq[k++ & 255], out);
    benchmark::DoNotOptimize(out);
  }
  state.SetLabel(robot.name());
}
struct KdlFrameOut : KDL::Frame {
  explicit KdlFrameOut(int) {}
};
void BM_KdlFkNJoint(benchmark::State& state) {
  RunKdlNJoint<KDL::ChainFkSolverPos_recursive, KdlFrameOut>(
      state, [](auto& s, const KDL::JntArray& q, KdlFrameOut& f) { s.JntToCart(q, f); });
}
BENCHMARK(BM_KdlFkNJoint)->Arg(0)->Arg(1);
void BM_KdlJacobianNJoint(benchmark::State& state) {
  RunKdlNJoint<KDL::ChainJntToJacSolver, KDL::Jacobian>(
      state, [](auto& s, const KDL::JntArray& q, KDL::Jacobian& j) { s.JntToJac(q, j); });
}
BENCHMARK(BM_KdlJacobianNJoint)->Arg(0)->Arg(1);

// Cross-check: pose and Jacobian against KDL's on 256 random readings (printed in the summary).
void CrossCheckNJoint() {
  for (int which : {0, 1}) {
    const RobotModel robot = NJointArm(which);
    const KDL::Chain chain = KdlChain(robot);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    KDL::JntArray q(robot.num_joints());
    KDL::Jacobian J(robot.num_joints());
    KDL::Frame f;
    double dp = 0, dr = 0, dj = 0;
    for (const JointValues& v : RandomReadings(robot, 256)) {
      q.data = v;
      fk.JntToCart(q, f);
      jac.JntToJac(q, J);
      const Rigid3 m = robot.BaseFromWrist(v);
      Eigen::Matrix3d r;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r(a, b) = f.M(a, b);
      dp = std::max(dp, (Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z()) - m.translation).norm());
      dr = std::max(dr, (r - m.rotation).norm());
      dj = std::max(dj, (J.data - robot.GeometricJacobian(v)).norm());
    }
    std::printf("  %s (%d joints) vs KDL: max |p - p_KDL| %.2e mm, |R - R_KDL| %.2e, |J - J_KDL| %.2e\n",
                robot.name().c_str(), robot.num_joints(), dp, dr, dj);
  }
}

void BM_KdlFk(benchmark::State& state) {
  const KDL::Chain chain = KdlChain(RobotModel::AidV5());
  KDL::ChainFkSolverPos_recursive fk(chain);
  const auto qs = RandomJoints(256);
  std::vector<KDL::JntArray> jq(256, KDL::JntArray(6));
  for (int k = 0; k < 256; ++k) jq[k].data = qs[k];
  KDL::Frame f;
  size_t k = 0;
  for (auto _ : state) {
    fk.JntToCart(jq[k++ & 255], f);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_KdlFk);

// KDL's numeric IK (Levenberg-Marquardt) finds ONE solution from a start 0.1 rad away per joint.
void BM_KdlIkLmaOneSolution(benchmark::State& state) {
  const RobotModel robot = RobotModel::AidV5();
  const KDL::Chain chain = KdlChain(robot);
  KDL::ChainIkSolverPos_LMA ik(chain);
  const auto qs = RandomJoints(256);
  std::vector<KDL::Frame> targets;
  std::vector<KDL::JntArray> starts(256, KDL::JntArray(6));
  for (int k = 0; k < 256; ++k) {
    targets.push_back(ToKdl(robot.BaseFromWrist(qs[k])));
    starts[k].data = qs[k] + JointVector::Constant(0.1);
  }
  KDL::JntArray out(6);
  size_t k = 0;
  for (auto _ : state) {
    const size_t i = k++ & 255;
    benchmark::DoNotOptimize(ik.CartToJnt(starts[i], targets[i], out));
  }
}
BENCHMARK(BM_KdlIkLmaOneSolution);
#endif

// Thread CPU time per call (the machine is shared: wall time moves with the load, CPU time less).
double ThreadCpuNs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
}

template <typename F>
double NsPerCall(int n, F&& f) {
  const double t0 = ThreadCpuNs();
  for (int i = 0; i < n; ++i) f(i);
  return (ThreadCpuNs() - t0) / n;
}

void PrintRatios() {
  const RobotModel robot = RobotModel::AidV5();
  const InverseKinematics ik = InverseKinematics::Create(robot).solver.value();
  const auto qs = RandomJoints(256);
  std::vector<Rigid3> poses;
  for (const auto& q : qs) poses.push_back(robot.BaseFromWrist(q));
  double sink = 0;
  const double fk = NsPerCall(2000000, [&](int i) { sink += robot.BaseFromWrist(qs[i & 255]).translation.x(); });
  const double iks = NsPerCall(200000, [&](int i) { sink += ik.Solve(poses[i & 255]).num_solutions; });
  std::printf("\nrobot_benchmark summary (aid-v5, thread CPU time per call):\n  eyeinhand fk %.1f ns (goal < 200), all-IK %.1f ns (goal < 2000)\n", fk, iks);
#ifdef EYEINHAND_HAVE_KDL
  const KDL::Chain chain = KdlChain(robot);
  KDL::ChainFkSolverPos_recursive kfk(chain);
  KDL::ChainIkSolverPos_LMA kik(chain);
  std::vector<KDL::JntArray> jq(256, KDL::JntArray(6)), starts(256, KDL::JntArray(6));
  std::vector<KDL::Frame> targets;
  for (int k = 0; k < 256; ++k) {
    jq[k].data = qs[k];
    starts[k].data = qs[k] + JointVector::Constant(0.1);
    targets.push_back(ToKdl(poses[k]));
  }
  KDL::Frame f;
  KDL::JntArray out(6);
  const double kdl_fk = NsPerCall(500000, [&](int i) { kfk.JntToCart(jq[i & 255], f); sink += f.p.x(); });
  const double kdl_ik = NsPerCall(20000, [&](int i) { sink += kik.CartToJnt(starts[i & 255], targets[i & 255], out); });
  // Agreement of the two forward models.
  double max_diff = 0;
  for (int k = 0; k < 256; ++k) {
    kfk.JntToCart(jq[k], f);
    max_diff = std::max(max_diff, (Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z()) - poses[k].translation).norm());
  }
  std::printf("  KDL fk %.1f ns -> ratio KDL/eyeinhand %.1fx (max |p_KDL - p| = %.2e mm)\n", kdl_fk, kdl_fk / fk, max_diff);
  std::printf("  KDL ChainIkSolverPos_LMA, one solution from a start 0.1 rad away: %.1f ns -> ratio KDL(1 sol)/eyeinhand(all) %.1fx\n",
              kdl_ik, kdl_ik / iks);
  CrossCheckNJoint();
#else
  std::printf("  (KDL not installed: no peer figures)\n");
#endif
  if (sink == 12345.678) std::printf(" ");
}

}  // namespace
}  // namespace eyeinhand

int main(int argc, char** argv) {
  return eyeinhand::bench::RunBenchmarksThenSummary(argc, argv, eyeinhand::PrintRatios);
}
