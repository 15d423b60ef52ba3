// Simulated OBS.json views of a planar board for the end-to-end tests (not installed).
#pragma once

#include <cmath>
#include <random>
#include <string>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/observations_json.h"

namespace eyeinhand::e2e {

// `num_views` views of a 9 x 12 board (pitch 30 mm) seen by `truth` about `distance` mm ahead
// (lateral offset up to +-`offset` mm, tilted by up to 0.6 rad about a random axis), with Gaussian
// pixel noise of sd `noise_px`. A view with a corner outside the image (1 px margin) or more than
// `max_off_axis_deg` off the optical axis is drawn again.
inline Observations BoardViews(const Camera& truth, int num_views, double distance, double offset, double noise_px,
                               double max_off_axis_deg, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Observations obs;
  obs.width = truth.width();
  obs.height = truth.height();
  while (static_cast<int>(obs.views.size()) < num_views) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = RotationFromAxisAngle(axis, 0.6 * std::abs(u(rng)));
    const Rigid3 pose(R, Eigen::Vector3d(offset * u(rng), offset * u(rng), distance) - R * Eigen::Vector3d(165, 120, 0));
    View view;
    view.name = "v" + std::to_string(obs.views.size());
    bool ok = true;
    for (int r = 0; r < 9 && ok; ++r)
      for (int c = 0; c < 12 && ok; ++c) {
        PointObservation p;
        p.object = Eigen::Vector3d(30.0 * c, 30.0 * r, 0.0);
        const Eigen::Vector3d x = pose * p.object;
        ok = std::atan2(x.head<2>().norm(), x.z()) < max_off_axis_deg * M_PI / 180.0 && truth.Project(x, &p.image) &&
             p.image.x() > 0 && p.image.y() > 0 && p.image.x() < truth.width() - 1 &&
             p.image.y() < truth.height() - 1;
        p.image += Eigen::Vector2d(noise(rng), noise(rng));
        view.points.push_back(p);
      }
    if (ok) obs.views.push_back(view);
  }
  return obs;
}

}  // namespace eyeinhand::e2e
