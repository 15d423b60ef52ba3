// Private helpers of the calib module shared by its source files
// (not installed, not part of the public API).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <span>

#include <string>
#include <vector>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/calib/linear.h"
#include "eyeinhand/calib/point_set.h"
#include "eyeinhand/geometry/rigid3.h"

namespace eyeinhand::internal {

// Rows of a `cols`-wide grid over a width x height image in the image's aspect ratio (at least 2):
// the default of ProjectionDiffOptions::rows and of ProjectionUncertaintyOverImage.
inline int ImageGridRows(int cols, int width, int height) {
  return width > 0 ? std::max(2, static_cast<int>(std::lround(cols * double(height) / width))) : 2;
}

// Centroid, singular values (descending) and right singular vectors (columns, det +1) of the
// centred object points, computed by a streaming Givens QR of the N x 3 centred matrix (no heap,
// singular values accurate to ~1e-16 of the largest, unlike the eigenvalues of the scatter matrix).
// Returns false when a point is not finite (outputs untouched) or there are no points.
bool CentredPointSvd(std::span<const PointObservation> points, Eigen::Vector3d* centroid,
                     Eigen::Vector3d* singular_values, Eigen::Matrix3d* right_vectors);

// Zhang (2000) sec. 3.1 / RR-0994 pinhole: cam_from_plane from H = K [r1 r2 t] (up to scale), with
// lambda = 1 / |K^-1 h1|, r3 = r1 x r2, the rotation projected onto SO(3), the sign of lambda
// chosen so that the plane origin has positive depth.
Rigid3 CamFromPlaneFromHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& image_from_plane);

// EstimatePoseLinear with steps that a caller refining the pose nonlinearly can skip:
// `polish`, the iterative refinement of the Lagrange solution (it brings the noise-free error from
// ~cond^2 eps to ~cond eps); `reproject`, the depth test and reprojection RMS of the result
// (rms_px stays 0; CheckLinearPose does it later); `resolve_translation`, the translation re-solved
// for the rotation once it is projected onto SO(3) (a better start for the nonlinear step: the
// projection alone moves every image point; it is not the report's (3.16), so the public linear
// pose keeps it off).
struct LinearPoseOptions {
  bool polish = true;
  bool reproject = true;
  bool resolve_translation = false;
};
LinearPoseResult EstimatePoseLinear(const Camera& camera, std::span<const PointObservation> points,
                                    const LinearPoseOptions& options);
// The depth test and reprojection RMS skipped by reproject = false (status, message, rms_px).
void CheckLinearPose(const Camera& camera, std::span<const PointObservation> points,
                     LinearPoseResult* result);

// Intrinsics start for the wide-angle models (fisheye, double-sphere, eucm) from planar views: the
// generic polynomial ray model of Scaramuzza et al. (2006), fitted linearly with the principal
// point at the image centre, then the model's radial map fitted to its rays (wide_angle_init.cc).
// fx = fy; the poses are left to the caller.
struct WideAngleStart {
  Status status = Status::kDegenerate;
  std::string message;
  Camera camera;
};
WideAngleStart InitializeWideAngleFromPlanarViews(const std::vector<View>& views, CameraModelId model,
                                                  int width, int height);

// The linear initial estimate of CalibrateCamera (calibrate_init.cc): checks the views, then
// Lagrange (3.6)-(3.14) when some view has >= 6 non-coplanar points, otherwise (planar views) the
// generic ray model for the wide-angle models or Zhang's homography method; then every view's pose
// by the linear pose method (3.16) with those intrinsics. Fixed values and equal_focal applied.
struct CalibrationStart {
  Status status = Status::kOk;
  std::string message;
  Camera camera;
  std::vector<Rigid3> cam_from_object;
};
CalibrationStart InitializeCalibration(const std::vector<View>& views, int width, int height,
                                       const CalibrationOptions& options);

}  // namespace eyeinhand::internal
