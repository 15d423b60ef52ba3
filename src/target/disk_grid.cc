#include "eyeinhand/target/disk_grid.h"

namespace eyeinhand {

std::vector<Eigen::Vector3d> DiskGridTarget::PlaneCentres(int stage) const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(rows * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out.push_back(Centre(stage, r, c));
  return out;
}

std::vector<Eigen::Vector3d> DiskGridTarget::Centres() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(rows * cols * stage_z.size());
  for (int s = 0; s < static_cast<int>(stage_z.size()); ++s)
    for (const auto& p : PlaneCentres(s)) out.push_back(p);
  return out;
}

}  // namespace eyeinhand
