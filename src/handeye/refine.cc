// Nonlinear refinement of wrist_from_cam and base_from_object (see handeye.h, kRefine).
//
// Parameters x = (w_X, T_X, w_Z, T_Z [, camera]) with X = wrist_from_cam, Z = base_from_object,
// rotations as rotation vectors updated by left perturbation: R <- Exp(dw) R.
//
// On points: r = Project(x_cam) - measured pixel, with
//   x_cam = R_X^T (R_A^T (Z p - T_A) - T_X)                                    (chain 1.8 inverted)
//   dx/dw_X = R_X^T As(v), dx/dT_X = -R_X^T, dx/dw_Z = -R_X^T R_A^T As(R_Z p), dx/dT_Z = R_X^T R_A^T,
//   v = R_A^T (Z p - T_A) - T_X.
// On poses: e_i = [Log(R_W R_Z^T); T_W - T_Z], W = A_i X B_i, whitened by the covariance propagated
// from the pose noise (robot left-perturbation in the base frame, camera in the camera frame):
//   cov(rot) = (s_Ar^2 + s_Br^2) I,  cov(trans) = (s_At^2 + s_Bt^2) I + s_Ar^2 As(v) As(v)^T,
//   cov(rot, trans) = s_Ar^2 As(v),  v = T_W - T_A.
#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/handeye/handeye.h"
#include "eyeinhand/util/error.h"
#include "eyeinhand/util/least_squares.h"
#include "handeye_internal.h"

namespace eyeinhand {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

void LeftPlus(const Eigen::VectorXd& dx, Eigen::VectorXd* x) {
  for (int block : {0, 6}) {
    const Eigen::Matrix3d r =
        RotationFromVector(dx.segment<3>(block)) * RotationFromVector(x->segment<3>(block));
    x->segment<3>(block) = VectorFromRotation(r);
  }
  for (int k = 3; k < 6; ++k) (*x)(k) += dx(k);
  for (int k = 9; k < x->size(); ++k) (*x)(k) += dx(k);
}

Rigid3 TransformAt(const Eigen::VectorXd& x, int block) {
  return Rigid3::FromRotationVector(x.segment<3>(block), x.segment<3>(block + 3));
}

struct NoiseModel {
  double robot_rot = 0.0, robot_trans = 0.0, cam_rot = 0.0, cam_trans = 0.0;  // sd (rad, length)
};

// Whitening matrices L^-1 of each pose's residual covariance.
std::vector<Matrix6d> Whiteners(std::span<const HandEyePose> poses, const std::vector<int>& used,
                                const Rigid3& x, const NoiseModel& noise) {
  std::vector<Matrix6d> out;
  for (int i : used) {
    const HandEyePose& p = poses[i];
    const Eigen::Vector3d v = p.base_from_wrist.rotation * (x * p.cam_from_object->translation);
    const Eigen::Matrix3d sv = Skew(v);
    const double ar2 = noise.robot_rot * noise.robot_rot;
    Matrix6d cov = Matrix6d::Zero();
    cov.topLeftCorner<3, 3>() = (ar2 + noise.cam_rot * noise.cam_rot) * Eigen::Matrix3d::Identity();
    cov.bottomRightCorner<3, 3>() =
        (noise.robot_trans * noise.robot_trans + noise.cam_trans * noise.cam_trans) *
            Eigen::Matrix3d::Identity() +
        ar2 * sv * sv.transpose();
    cov.topRightCorner<3, 3>() = ar2 * sv;
    cov.bottomLeftCorner<3, 3>() = ar2 * sv.transpose();
    Eigen::LLT<Matrix6d> llt(cov);
    const Matrix6d l = llt.matrixL();
    out.push_back(l.inverse());
  }
  return out;
}

// Raw pose residual [Log(R_W R_Z^T); T_W - T_Z] and its Jacobian in (dw_X, dT_X, dw_Z, dT_Z).
Vector6d PoseResidual(const HandEyePose& p, const Rigid3& x, const Rigid3& z,
                      Eigen::Matrix<double, 6, 12>* jac) {
  const Rigid3& a = p.base_from_wrist;
  const Rigid3& b = *p.cam_from_object;
  const Rigid3 w = a * x * b;
  const Eigen::Matrix3d e = w.rotation * z.rotation.transpose();
  Vector6d r;
  r.head<3>() = VectorFromRotation(e);
  r.tail<3>() = w.translation - z.translation;
  if (jac) {
    const Eigen::Matrix3d jinv = InverseLeftJacobianSO3(r.head<3>());
    jac->setZero();
    jac->block<3, 3>(0, 0) = jinv * a.rotation;
    jac->block<3, 3>(0, 6) = -jinv * e;
    jac->block<3, 3>(3, 0) = -a.rotation * Skew(x.rotation * b.translation);
    jac->block<3, 3>(3, 3) = a.rotation;
    jac->block<3, 3>(3, 9) = -Eigen::Matrix3d::Identity();
  }
  return r;
}

void FillCovariance(const LeastSquaresSummary& s, double scale, HandEyeResult* result) {
  result->variance_factor =
      s.num_residuals > s.num_parameters ? s.final_c2 / (s.num_residuals - s.num_parameters) : 0.0;
  if (s.inverse_normal_matrix.size() == 0) return;
  result->covariance = scale * s.inverse_normal_matrix.topLeftCorner<6, 6>();
  result->has_covariance = true;
  for (int k = 0; k < 3; ++k) {
    result->rotation_sd_deg(k) = DegFromRad(std::sqrt(std::max(result->covariance(k, k), 0.0)));
    result->translation_sd(k) = std::sqrt(std::max(result->covariance(k + 3, k + 3), 0.0));
  }
}

}  // namespace

HandEyeResult RefineHandEye(std::span<const HandEyePose> poses, const HandEyeResult& initial,
                            const HandEyeOptions& options, const Camera* camera) {
  std::string why;
  EYEINHAND_CHECK(options.IsValid(&why), why);
  HandEyeResult result = initial;
  result.method = HandEyeMethod::kRefine;
  result.has_covariance = false;
  if (!handeye_internal::CheckPoses(poses, &result)) return result;

  std::vector<int> used;
  for (size_t i = 0; i < poses.size(); ++i) used.push_back(static_cast<int>(i));

  bool all_points = camera != nullptr && options.use_points;
  for (const HandEyePose& p : poses)
    if (p.points.empty()) all_points = false;

  LeastSquaresOptions lso;
  lso.max_iterations = options.max_iterations;
  lso.compute_covariance = options.compute_covariance;

  Eigen::VectorXd x0(12);
  x0 << initial.wrist_from_cam.RotationVector(), initial.wrist_from_cam.translation,
      initial.base_from_object.RotationVector(), initial.base_from_object.translation;

  if (all_points) {
    const bool intr = options.refine_intrinsics;
    const int nc = intr ? camera->NumParams() : 0;
    // Camera parameters enter the solver scaled (x = param * scale) so that their Jacobian columns
    // have the norm of the pose columns: SolveLeastSquares damps with a multiple of the mean
    // diagonal of J^T J, which would otherwise freeze the intrinsics (Kd's column is ~1e7 larger).
    std::vector<double> scale(nc, 1.0);
    Eigen::VectorXd x(12 + nc);
    x.head<12>() = x0;
    for (int k = 0; k < nc; ++k) x(12 + k) = camera->params()[k];
    int m = 0;
    for (const HandEyePose& p : poses) m += 2 * static_cast<int>(p.points.size());
    Camera cam = *camera;
    auto f = [&](const Eigen::VectorXd& xv, Eigen::VectorXd* r, Eigen::MatrixXd* jac) -> bool {
      const Rigid3 xx = TransformAt(xv, 0), zz = TransformAt(xv, 6);
      for (int k = 0; k < nc; ++k) cam.params()[k] = xv(12 + k) / scale[k];
      r->resize(m);
      if (jac) jac->setZero(m, 12 + nc);
      const Eigen::Matrix3d rxt = xx.rotation.transpose();
      int row = 0;
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> jp;
      Eigen::Matrix<double, 2, Eigen::Dynamic> jc;
      for (const HandEyePose& p : poses) {
        const Rigid3& a = p.base_from_wrist;
        const Eigen::Matrix3d rat = a.rotation.transpose();
        for (const PointObservation& o : p.points) {
          const Eigen::Vector3d zp = zz.rotation * o.object;
          const Eigen::Vector3d v = rat * (zp + zz.translation - a.translation) - xx.translation;
          const Eigen::Vector3d xc = rxt * v;
          if (!cam.Project(xc, &px, jac ? &jp : nullptr, (jac && intr) ? &jc : nullptr)) return false;
          r->segment<2>(row) = px - o.image;
          if (jac) {
            jac->block<2, 3>(row, 0) = jp * rxt * Skew(v);
            jac->block<2, 3>(row, 3) = -jp * rxt;
            jac->block<2, 3>(row, 6) = -jp * rxt * rat * Skew(zp);
            jac->block<2, 3>(row, 9) = jp * rxt * rat;
            if (intr)
              for (int k = 0; k < nc; ++k) jac->block<2, 1>(row, 12 + k) = jc.col(k) / scale[k];
          }
          row += 2;
        }
      }
      return true;
    };
    if (intr) {
      Eigen::VectorXd r0;
      Eigen::MatrixXd j0;
      if (f(x, &r0, &j0)) {
        const double ref = j0.leftCols<12>().colwise().norm().mean();
        for (int k = 0; k < nc; ++k) {
          const double c = j0.col(12 + k).norm();
          if (c > 0.0 && ref > 0.0) scale[k] = c / ref;
          x(12 + k) *= scale[k];
        }
      }
    }
    const LeastSquaresSummary s = SolveLeastSquares(f, &x, lso, LeftPlus);
    result.iterations = s.iterations;
    if (s.status == Status::kInvalidInput) {
      result.status = Status::kNoConvergence;
      result.message = "refine: a target point falls behind the camera at the initial estimate";
      return result;
    }
    result.wrist_from_cam = TransformAt(x, 0);
    result.base_from_object = TransformAt(x, 6);
    if (intr) {
      for (int k = 0; k < nc; ++k) cam.params()[k] = x(12 + k) / scale[k];
      result.camera = cam;
    }
    result.refined_on_points = true;
    const int dof = s.num_residuals - s.num_parameters;
    const double sigma2 = dof > 0 ? s.final_c2 / dof : 0.0;
    FillCovariance(s, sigma2, &result);
    result.rms_px = std::sqrt(s.final_c2 / std::max(1, m / 2));
    result.status = s.status;
    std::ostringstream msg;
    msg.precision(4);
    msg << "refine on " << m / 2 << " target points of " << poses.size() << " poses: " << s.message
        << "; RMS " << result.rms_px << " px";
    result.message = msg.str();
    return result;
  }

  // Pose-based refinement.
  NoiseModel noise;
  noise.robot_rot = RadFromDeg(options.robot_rotation_sd_deg);
  noise.robot_trans = options.robot_translation_sd;
  noise.cam_rot = RadFromDeg(options.camera_rotation_sd_deg);
  noise.cam_trans = options.camera_translation_sd;
  const bool estimate_noise = noise.robot_rot == 0.0 && noise.robot_trans == 0.0 && noise.cam_rot == 0.0 &&
                              noise.cam_trans == 0.0;
  if (estimate_noise) {
    noise.cam_rot = RadFromDeg(0.1);
    noise.cam_trans = 1.0;
  }
  // Avoid a singular covariance when one component is exactly zero.
  const double floor_rot = 1e-9, floor_trans = 1e-9;
  if (noise.robot_rot + noise.cam_rot < floor_rot) noise.cam_rot = floor_rot;
  if (noise.robot_trans + noise.cam_trans + noise.robot_rot < floor_trans) noise.cam_trans = floor_trans;

  Eigen::VectorXd x = x0;
  LeastSquaresSummary s;
  const int passes = estimate_noise ? 3 : 2;
  for (int pass = 0; pass < passes; ++pass) {
    const std::vector<Matrix6d> whiten = Whiteners(poses, used, TransformAt(x, 0), noise);
    auto f = [&](const Eigen::VectorXd& xv, Eigen::VectorXd* r, Eigen::MatrixXd* jac) -> bool {
      const Rigid3 xx = TransformAt(xv, 0), zz = TransformAt(xv, 6);
      r->resize(6 * used.size());
      if (jac) jac->resize(6 * used.size(), 12);
      Eigen::Matrix<double, 6, 12> jp;
      for (size_t k = 0; k < used.size(); ++k) {
        const Vector6d e = PoseResidual(poses[used[k]], xx, zz, jac ? &jp : nullptr);
        r->segment<6>(6 * k) = whiten[k] * e;
        if (jac) jac->block<6, 12>(6 * k, 0) = whiten[k] * jp;
      }
      return true;
    };
    s = SolveLeastSquares(f, &x, lso, LeftPlus);
    if (estimate_noise && pass + 1 < passes) {
      // Camera noise from the raw residuals (robot assumed exact), dof-corrected.
      double sr = 0.0, st = 0.0;
      const Rigid3 xx = TransformAt(x, 0), zz = TransformAt(x, 6);
      for (int i : used) {
        const Vector6d e = PoseResidual(poses[i], xx, zz, nullptr);
        sr += e.head<3>().squaredNorm();
        st += e.tail<3>().squaredNorm();
      }
      const double n = static_cast<double>(used.size());
      const double corr = 6.0 * n / std::max(6.0 * n - 12.0, 1.0);
      noise.cam_rot = std::max(std::sqrt(sr * corr / (3.0 * n)), floor_rot);
      noise.cam_trans = std::max(std::sqrt(st * corr / (3.0 * n)), floor_trans);
    }
  }
  result.iterations = s.iterations;
  result.wrist_from_cam = TransformAt(x, 0);
  result.base_from_object = TransformAt(x, 6);
  const int dof = s.num_residuals - s.num_parameters;
  FillCovariance(s, estimate_noise && dof > 0 ? s.final_c2 / dof : 1.0, &result);
  result.status = s.status;
  std::ostringstream msg;
  msg.precision(4);
  msg << "refine on " << used.size() << " poses (";
  if (estimate_noise)
    msg << "noise estimated: camera " << DegFromRad(noise.cam_rot) << " deg, " << noise.cam_trans;
  else
    msg << "noise given";
  msg << "): " << s.message;
  result.message = msg.str();
  return result;
}

}  // namespace eyeinhand
