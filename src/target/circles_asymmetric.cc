#include "eyeinhand/target/circles_asymmetric.h"

#include <cmath>

namespace eyeinhand {

bool AsymmetricCircleGridTarget::IsValid(std::string* why) const {
  std::string w;
  if (rows < 2 || cols < 2 || rows > 1000 || cols > 1000) w = "rows and cols must be in [2, 1000]";
  else if (!std::isfinite(spacing) || spacing <= 0) w = "spacing must be a positive number";
  else if (!std::isfinite(radius) || radius <= 0 || radius * std::sqrt(2.0) >= spacing)
    w = "radius must be positive and below spacing / sqrt(2) (neighbouring disks would touch)";
  if (why) *why = w;
  return w.empty();
}

}  // namespace eyeinhand
