#include "eyeinhand/target/rr0994_setups.h"

#include "eyeinhand/geometry/rotation.h"

namespace eyeinhand {
namespace {

// A printed rotation matrix (4 decimals), projected onto SO(3).
Eigen::Matrix3d PrintedRotation(double a, double b, double c, double d, double e, double f, double g, double h,
                                double i) {
  Eigen::Matrix3d m;
  m << a, b, c, d, e, f, g, h, i;
  return ProjectToSO3(m);
}

}  // namespace

Camera Rr0994SimulationCamera() { return Camera::Rr0994(400.0, 500.0, 121.0, 141.0, 0.0, 256, 256); }

Rigid3 CalibrationStudyCamFromObject() {
  const Eigen::Vector3d t_deg(14.912, 16.920, 31.362);
  return Rigid3::FromRotationVector(t_deg * (kPi / 180.0), {-100.0, -120.0, 500.0});
}

DiskGridTarget DefaultDiskGridTarget() {
  DiskGridTarget t;
  t.rows = 6;
  t.cols = 8;
  t.pitch = 32.0;
  t.radius = 8.0;
  t.origin = Eigen::Vector2d::Zero();
  t.stage_z = {0.0, 50.0, 100.0, 150.0, 200.0};
  return t;
}

DiskGridTarget CalibrationStudyTarget() {
  DiskGridTarget t = DefaultDiskGridTarget();  // the same layout and stage positions
  t.pitch = 30.0;
  t.radius = 5.0;
  t.origin = Eigen::Vector2d(10.0, -20.0);
  return t;
}

Rigid3 HandEyeStudyWristFromCam() {
  return Rigid3(PrintedRotation(0.9999, -0.0003, -0.0143, 0.0008, 0.9995, 0.0314, 0.0143, -0.0314, 0.9994),
                Eigen::Vector3d(0.0, -8.0, 189.0));
}

Rigid3 HandEyeStudyBaseFromObject() {
  return Rigid3(PrintedRotation(0.9992, -0.0404, -0.0044, 0.0403, 0.9986, -0.0335, 0.0057, 0.0333, 0.9994),
                Eigen::Vector3d(-156.0, -166.0, 1609.0));
}

std::vector<Rigid3> HandEyeStudyValidationBaseFromCam() {
  return {Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1000)),
          Rigid3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(50, 50, 1050)),
          Rigid3(PrintedRotation(0.9924, 0.0869, -0.0871, -0.0944, 0.9917, -0.0867, 0.0789, 0.0943, 0.9924),
                 Eigen::Vector3d(50, 50, 1050))};
}

std::vector<Eigen::Vector3d> HandEyeStudyTargetPoints() {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 8; ++j) pts.emplace_back(20.0 * i, 20.0 * j, -50.0 * k);
  return pts;
}

Rigid3 JointZeroCellWristFromCam() {
  return Rigid3(RotationFromAxisAngle(Eigen::Vector3d(1, 1, 0).normalized(), RadFromDeg(1.98)),
                Eigen::Vector3d(0, -8, 189));
}

}  // namespace eyeinhand
