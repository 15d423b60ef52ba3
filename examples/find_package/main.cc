// Calibrates the report's camera from the noise-free 240-point set and prints Fx (expects 400).
#include <cstdio>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/sim/rr0994_study.h"

int main() {
  const eyeinhand::Rr0994Scene scene = eyeinhand::DefaultRr0994Scene();
  const std::vector<eyeinhand::View> views = {{"grid", scene.ExactObservations()}};
  const eyeinhand::CalibrationResult result = eyeinhand::CalibrateCamera(views, 256, 256);
  if (!result.IsUsable()) {
    std::fprintf(stderr, "%s\n", result.message.c_str());
    return 1;
  }
  std::printf("fx %.6f\n", result.camera.fx());
  return std::abs(result.camera.fx() - 400.0) < 1e-6 ? 0 : 1;
}
