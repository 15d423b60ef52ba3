#include "eyeinhand/camera/camera.h"

#include <cmath>

#include "eyeinhand/util/error.h"

namespace eyeinhand {

std::string_view CameraModelName(CameraModelId model) {
  return VisitCameraModel(model, [](auto m) { return decltype(m)::kName; });
}

std::optional<CameraModelId> CameraModelFromName(std::string_view name) {
  for (CameraModelId id : kAllCameraModels)
    if (CameraModelName(id) == name) return id;
  return std::nullopt;
}

std::string CameraModelNameList() {
  std::string list;
  for (CameraModelId id : kAllCameraModels)
    list += (list.empty() ? "" : ", ") + std::string(CameraModelName(id));
  return list;
}

int NumCameraParams(CameraModelId model) {
  return VisitCameraModel(model, [](auto m) { return decltype(m)::kNumParams; });
}

std::span<const std::string_view> CameraParamNames(CameraModelId model) {
  return VisitCameraModel(model, [](auto m) -> std::span<const std::string_view> {
    return decltype(m)::kParamNames;
  });
}

std::span<const std::string_view> CameraDefaultFixedParams(CameraModelId model) {
  return VisitCameraModel(model, [](auto m) -> std::span<const std::string_view> {
    return decltype(m)::kDefaultFixed;
  });
}

Camera::Camera(CameraModelId model, int width, int height, std::vector<double> params)
    : model_(model), width_(width), height_(height), params_(std::move(params)) {
  EYEINHAND_CHECK(static_cast<int>(params_.size()) == NumCameraParams(model),
                  "camera model " << CameraModelName(model) << " takes " << NumCameraParams(model)
                                  << " parameters, got " << params_.size());
  validity_params_ = params_;
  max_valid_radius2_ = VisitCameraModel(model_, [&](auto m) {
    return eyeinhand::MaxValidRadius2<decltype(m)>(params_.data());
  });
}

double Camera::MaxValidRadius2() const {
  if (params_ == validity_params_) return max_valid_radius2_;
  return VisitCameraModel(model_, [&](auto m) {
    return eyeinhand::MaxValidRadius2<decltype(m)>(params_.data());
  });
}

bool Camera::InValidRegion(const Eigen::Vector2d& m) const {
  const double max_r2 = MaxValidRadius2();
  return VisitCameraModel(model_, [&](auto model) {
    return eyeinhand::InValidRegion<decltype(model)>(params_.data(), m, max_r2);
  });
}

Camera Camera::Rr0994(double fx, double fy, double cx, double cy, double kd, int width, int height) {
  return Camera(CameraModelId::kRr0994, width, height, {fx, fy, cx, cy, kd});
}

Camera Camera::OpenCv(const OpenCvIntrinsics& p) {
  return Camera(CameraModelId::kOpenCv, p.width, p.height,
                {p.fx, p.fy, p.cx, p.cy, p.k1, p.k2, p.p1, p.p2, p.k3, 0.0});
}

bool Camera::SetParams(std::vector<double> params) {
  if (static_cast<int>(params.size()) != NumCameraParams(model_)) return false;
  params_ = std::move(params);
  return true;
}

int Camera::ParamIndex(std::string_view name) const {
  const auto names = ParamNames();
  for (int i = 0; i < static_cast<int>(names.size()); ++i)
    if (names[i] == name) return i;
  return -1;
}

double Camera::Param(std::string_view name) const {
  const int i = ParamIndex(name);
  EYEINHAND_CHECK(i >= 0, "camera model " << CameraModelName(model_) << " has no parameter '"
                                          << name << "'");
  return params_[i];
}

bool Camera::HasNoDistortion() const {
  switch (model_) {
    case CameraModelId::kFisheye: return false;  // equidistant even with k1..k4 = 0
    case CameraModelId::kEucm: return params_[EucmModel::kAlpha] == 0.0;
    case CameraModelId::kDoubleSphere:
      return params_[DoubleSphereModel::kAlpha] == 0.0 && params_[DoubleSphereModel::kXi] == 0.0;
    default: break;
  }
  for (int i = 4; i < NumParams(); ++i)
    if (params_[i] != 0.0 && ParamNames()[i] != "skew") return false;
  return true;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  const int skew = ParamIndex("skew");
  k << fx(), skew >= 0 ? params_[skew] : 0.0, cx(), 0.0, fy(), cy(), 0.0, 0.0, 1.0;
  return k;
}

bool Camera::Project(const Eigen::Vector3d& x_in_cam, Eigen::Vector2d* pixel,
                     Eigen::Matrix<double, 2, 3>* J_pixel_point,
                     Eigen::Matrix<double, 2, Eigen::Dynamic>* J_pixel_params) const {
  if (!(x_in_cam.z() > 0.0) || !x_in_cam.allFinite()) return false;
  if (!InValidRegion(Eigen::Vector2d(x_in_cam.x() / x_in_cam.z(), x_in_cam.y() / x_in_cam.z())))
    return false;
  VisitCameraModel(model_, [&](auto model) {
    using M = decltype(model);
    typename M::ParamJacobian J;
    *pixel = ProjectWithModel<M>(params_.data(), x_in_cam, J_pixel_point,
                                 J_pixel_params ? &J : nullptr);
    if (J_pixel_params) *J_pixel_params = J;
  });
  return pixel->allFinite();
}

Eigen::Vector2d Camera::ImageFromNormalized(const Eigen::Vector2d& m) const {
  return VisitCameraModel(model_, [&](auto model) {
    return ImageFromNormalizedWithModel<decltype(model)>(params_.data(), m);
  });
}

std::optional<Eigen::Vector2d> Camera::NormalizedFromImage(const Eigen::Vector2d& pixel) const {
  Eigen::Vector2d m;
  const double max_r2 = MaxValidRadius2();
  const bool ok = VisitCameraModel(model_, [&](auto model) {
    return NormalizedFromImageWithModel<decltype(model)>(params_.data(), pixel, &m, max_r2);
  });
  if (!ok) return std::nullopt;
  return m;
}

std::optional<Eigen::Vector3d> Camera::RayFromImage(const Eigen::Vector2d& pixel) const {
  const auto m = NormalizedFromImage(pixel);
  if (!m) return std::nullopt;
  return Eigen::Vector3d(m->x(), m->y(), 1.0).normalized();
}

bool Camera::IsValid(std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  for (int i = 0; i < NumParams(); ++i)
    if (!std::isfinite(params_[i]))
      return fail("camera parameter '" + std::string(ParamNames()[i]) + "' is not finite");
  if (!(fx() > 0.0) || !(fy() > 0.0)) return fail("focal lengths fx and fy must be positive");
  if (width_ <= 0 || height_ <= 0) return fail("image_size must be positive");
  const char* bad = VisitCameraModel(model_, [&](auto m) { return decltype(m)::CheckParams(params_.data()); });
  if (bad != nullptr) return fail(bad);
  return true;
}

}  // namespace eyeinhand
