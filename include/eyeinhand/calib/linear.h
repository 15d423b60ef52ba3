// Linear (closed-form) estimates that initialise the nonlinear calibration.
//
//  * CalibrateLinear: RR-0994 eqs. (3.6)-(3.14), Faugeras-Toscani with the Lagrange / eigenvector
//    solution, Kd = 0, from >= 6 non-coplanar points of one view. Biased under noise (Table 3.1).
//  * EstimatePoseLinear: RR-0994 eq. (3.16), the same with known intrinsics (>= 6 non-coplanar
//    points); for coplanar points (a flat board) the pose comes from the plane's homography.
//    Distortion is removed first with the camera's inverse model.
//  * Rotations are projected onto SO(3) (the linear estimate is not exactly orthonormal).
#pragma once

#include <span>
#include <string>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct LinearCalibrationResult : ResultStatus {
  Camera camera;            // rr0994 model, kd = 0
  Rigid3 cam_from_object;   // rotation projected onto SO(3)
  double lambda = 0.0;      // smallest eigenvalue of E (3.13) = the minimised criterion C (3.11)
  double rms_px = 0.0;      // reprojection RMS of the returned model
};

// RR-0994 (3.6)-(3.14). width/height are stored in the returned camera.
// Fails with kInvalidInput (< 6 points, non-finite values) or kDegenerate (coplanar or collinear
// points, points behind the camera, imaginary focal length) and a message saying which.
LinearCalibrationResult CalibrateLinear(std::span<const PointObservation> points, int width, int height);

struct LinearPoseResult : ResultStatus {
  Rigid3 cam_from_object;
  double rms_px = 0.0;
};

// RR-0994 (3.16) for >= 6 non-coplanar points; homography decomposition for >= 4 coplanar points.
LinearPoseResult EstimatePoseLinear(const Camera& camera, std::span<const PointObservation> points);

}  // namespace eyeinhand
