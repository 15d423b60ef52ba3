// Test-only helpers for the linear calibration tests: random cameras, targets and poses whose points
// all lie in front of the camera and inside the image, projected exactly (no noise).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "eyeinhand/calib/point_set.h"
#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/target/rr0994_setups.h"
#include "eyeinhand/testing/random.h"

namespace eyeinhand::testing {

inline double Uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// fx in [200, 1500], fy/fx in [0.7, 1.3], principal point up to 15% of the size off-centre.
inline Camera RandomPinholeCamera(std::mt19937& rng, CameraModelId model = CameraModelId::kRr0994) {
  const int width = 320 + 32 * static_cast<int>(Uniform(rng, 0, 20));
  const int height = 240 + 24 * static_cast<int>(Uniform(rng, 0, 20));
  const double fx = Uniform(rng, 200, 1500), fy = fx * Uniform(rng, 0.7, 1.3);
  const double cx = 0.5 * (width - 1) + Uniform(rng, -0.15, 0.15) * width;
  const double cy = 0.5 * (height - 1) + Uniform(rng, -0.15, 0.15) * height;
  std::vector<double> params(NumCameraParams(model), 0.0);
  params[0] = fx, params[1] = fy, params[2] = cx, params[3] = cy;
  return Camera(model, width, height, std::move(params));
}

struct Scene {
  Camera camera;
  Rigid3 cam_from_object;
  std::vector<PointObservation> points;
};

// Pixels of object points through the camera (exact).
inline void ProjectAll(const Camera& camera, const Rigid3& cam_from_object,
                       std::vector<PointObservation>* points) {
  for (auto& p : *points) camera.Project(cam_from_object * p.object, &p.image);
}

// Random non-coplanar points: pixels uniform inside the image (5% margin), depths in
// [depth, 1.6 depth], expressed in a random object frame (random rotation, origin offset).
inline Scene RandomScene3D(std::mt19937& rng, const Camera& camera, int num_points) {
  Scene scene{camera, {}, {}};
  const double depth = Uniform(rng, 200, 2000);
  const Eigen::Matrix3d r = RandomRotation(rng);
  const Eigen::Vector3d origin_in_cam(Uniform(rng, -0.3, 0.3) * depth, Uniform(rng, -0.3, 0.3) * depth,
                                      depth * Uniform(rng, 0.8, 1.8));
  scene.cam_from_object = Rigid3(r, origin_in_cam);
  const Rigid3 object_from_cam = scene.cam_from_object.Inverse();
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Vector2d pixel(Uniform(rng, 0.05, 0.95) * camera.width(),
                                Uniform(rng, 0.05, 0.95) * camera.height());
    const Eigen::Vector3d ray = *camera.RayFromImage(pixel);
    const Eigen::Vector3d x = ray * (Uniform(rng, 1.0, 1.6) * depth / ray.z());
    scene.points.push_back({object_from_cam * x, Eigen::Vector2d::Zero()});
  }
  ProjectAll(camera, scene.cam_from_object, &scene.points);
  return scene;
}

// A planar board (object z = 0) tilted by up to `max_tilt_deg` about a random in-plane axis, all its
// points inside the image: pixels sampled in the image and intersected with the plane.
inline Scene RandomPlanarScene(std::mt19937& rng, const Camera& camera, int num_points,
                               double max_tilt_deg = 50.0, double min_tilt_deg = 15.0) {
  Scene scene{camera, {}, {}};
  const double depth = Uniform(rng, 200, 2000);
  const double tilt = RadFromDeg(Uniform(rng, min_tilt_deg, max_tilt_deg));
  const double axis_angle = Uniform(rng, 0, 2 * kPi);
  const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
  // Board axes in the camera: a rotation about z (in-plane), then the tilt; the board faces the
  // camera (its normal z_o points away from the camera, as when the target is seen from the front).
  const Eigen::Matrix3d r = RotationFromAxisAngle(axis, tilt) *
                            RotationFromAxisAngle(Eigen::Vector3d::UnitZ(), Uniform(rng, -kPi, kPi));
  const Eigen::Vector3d centre(Uniform(rng, -0.1, 0.1) * depth, Uniform(rng, -0.1, 0.1) * depth, depth);
  const Eigen::Vector3d normal = r.col(2);
  // Object origin: somewhere in the plane (not necessarily where the points are).
  const Eigen::Vector3d origin = centre + 0.2 * depth * (Uniform(rng, -1, 1) * r.col(0) +
                                                         Uniform(rng, -1, 1) * r.col(1));
  scene.cam_from_object = Rigid3(r, origin);
  const Rigid3 object_from_cam = scene.cam_from_object.Inverse();
  while (static_cast<int>(scene.points.size()) < num_points) {
    const Eigen::Vector2d pixel(Uniform(rng, 0.05, 0.95) * camera.width(),
                                Uniform(rng, 0.05, 0.95) * camera.height());
    const Eigen::Vector3d ray = *camera.RayFromImage(pixel);
    const double along = normal.dot(centre) / normal.dot(ray);
    const Eigen::Vector3d x = ray * along;
    if (!(x.z() > 0.3 * depth && x.z() < 3.0 * depth)) continue;  // grazing rays
    Eigen::Vector3d xo = object_from_cam * x;
    xo.z() = 0.0;
    scene.points.push_back({xo, Eigen::Vector2d::Zero()});
  }
  ProjectAll(camera, scene.cam_from_object, &scene.points);
  return scene;
}

inline double RelativeError(double estimate, double truth) {
  return std::abs(estimate - truth) / std::abs(truth);
}

// The report's true model (camera and pose of Tables 3.1-3.3) and the default 6 x 8 disk grid, pitch
// 32 mm, at 5 stage positions 50 mm apart along z_o (240 points): target/rr0994_setups.h.
inline Scene ReportScene() {
  Scene scene;
  scene.camera = Rr0994SimulationCamera();
  scene.cam_from_object = CalibrationStudyCamFromObject();
  for (const Eigen::Vector3d& x : DefaultDiskGridTarget().Centres()) scene.points.push_back({x, Eigen::Vector2d::Zero()});
  ProjectAll(scene.camera, scene.cam_from_object, &scene.points);
  return scene;
}

}  // namespace eyeinhand::testing
