// A calibrated (or to-be-calibrated) camera: model, image size and parameter vector.
// Models and their parameter order are in camera_models.h; conventions in docs/conventions.md.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eyeinhand/camera/camera_models.h"

namespace eyeinhand {

// "rr0994", "opencv", "opencv-rational", "fisheye", "double-sphere", "eucm".
std::string_view CameraModelName(CameraModelId model);
std::optional<CameraModelId> CameraModelFromName(std::string_view name);
int NumCameraParams(CameraModelId model);
std::span<const std::string_view> CameraParamNames(CameraModelId model);
// Parameters that calibration holds at 0 unless freed (skew, thin prism).
std::span<const std::string_view> CameraDefaultFixedParams(CameraModelId model);
// The model names joined by ", " (for messages).
std::string CameraModelNameList();

// The parameters of Camera::OpenCv, named at the call by designated initializers:
//   Camera::OpenCv({.fx = 800, .fy = 800, .cx = 319.5, .cy = 239.5, .k1 = -0.1,
//                   .width = 640, .height = 480})
// (the distortion coefficients left out are 0).
struct OpenCvIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  int width = 0, height = 0;
};

class Camera {
 public:
  Camera() = default;
  // params.size() must equal NumCameraParams(model) (checked: a caller bug otherwise).
  Camera(CameraModelId model, int width, int height, std::vector<double> params);

  // RR-0994 model (3.4) with Fx, Fy, Xc, Yc, Kd.
  static Camera Rr0994(double fx, double fy, double cx, double cy, double kd, int width, int height);
  // OpenCV-compatible Brown-Conrady model (skew 0).
  static Camera OpenCv(const OpenCvIntrinsics& intrinsics);

  CameraModelId model() const { return model_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  // The parameters to change in place (their number is the model's).
  std::span<double> mutable_params() { return params_; }
  // Replaces every parameter; false (and the camera unchanged) unless
  // params.size() == NumCameraParams(model()).
  [[nodiscard]] bool SetParams(std::vector<double> params);
  int NumParams() const { return static_cast<int>(params_.size()); }
  std::span<const std::string_view> ParamNames() const { return CameraParamNames(model_); }
  // Index of a parameter by name ("fx", "kd", ...), or -1.
  int ParamIndex(std::string_view name) const;
  double Param(std::string_view name) const;  // throws InvalidArgument for an unknown name

  double fx() const { return params_[0]; }
  double fy() const { return params_[1]; }
  double cx() const { return params_[2]; }
  double cy() const { return params_[3]; }
  // True when the model is the pinhole K (every distortion coefficient zero; never for fisheye).
  bool HasNoDistortion() const;
  // Pinhole matrix [fx skew cx; 0 fy cy; 0 0 1] (skew 0 for models without one).
  Eigen::Matrix3d K() const;

  // The validity region of the model (camera_models.h): m = (x/z, y/z) is projected only when
  // Model::Radius2(m) < MaxValidRadius2() (where the radial map increases; infinity when it does
  // everywhere).
  double MaxValidRadius2() const;
  bool InValidRegion(const Eigen::Vector2d& m) const;

  // Pixel of a point in the camera frame; false if the point is not in front (z <= 0), not
  // finite, or outside the validity region (where the projection folds over). Optional analytic
  // Jacobians with respect to the point and the parameters.
  bool Project(const Eigen::Vector3d& x_in_cam, Eigen::Vector2d* pixel,
               Eigen::Matrix<double, 2, 3>* J_pixel_point = nullptr,
               Eigen::Matrix<double, 2, Eigen::Dynamic>* J_pixel_params = nullptr) const;
  // Pixel of normalised coordinates m = (x/z, y/z).
  Eigen::Vector2d ImageFromNormalized(const Eigen::Vector2d& m) const;
  // Inverse of ImageFromNormalized to 1e-10 px inside the validity region; nullopt where the pixel
  // has no ray there.
  std::optional<Eigen::Vector2d> NormalizedFromImage(const Eigen::Vector2d& pixel) const;
  // Unit ray (z > 0) through a pixel.
  std::optional<Eigen::Vector3d> RayFromImage(const Eigen::Vector2d& pixel) const;

  // Checks finite parameters, positive focal lengths and image size; the reason on failure.
  bool IsValid(std::string* why = nullptr) const;

 private:
  CameraModelId model_ = CameraModelId::kRr0994;
  int width_ = 0;
  int height_ = 0;
  std::vector<double> params_ = std::vector<double>(Rr0994Model::kNumParams, 0.0);
  // MaxValidRadius2 for validity_params_ (recomputed on the fly when mutable_params() or
  // SetParams changed them).
  std::vector<double> validity_params_;
  double max_valid_radius2_ = 0.0;
};

}  // namespace eyeinhand
