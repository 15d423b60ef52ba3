// JSON of one joint-zero search (robot/joint_zeros.h ZeroSearchResult), shared by `zeros` and `demo`.
#pragma once

#include <nlohmann/json.hpp>

#include "eyeinhand/geometry/rotation.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/robot/joint_zeros.h"

namespace eyeinhand::cli {

inline nlohmann::json SearchJson(const ZeroSearchResult& r, const JointVector& truth) {
  nlohmann::json j;
  j["status"] = std::string(StatusName(r.status));
  if (!r.message.empty()) j["message"] = r.message;
  j["joints"] = nlohmann::json::array();
  for (size_t k = 0; k < r.joints.size(); ++k) {
    const int i = r.joints[k];
    j["joints"].push_back({{"name", "q0_" + std::to_string(i + 1)},
                           {"identified_deg", JsonNumber(DegFromRad(r.zeros[k]))},
                           {"true_deg", JsonNumber(DegFromRad(truth[i]))},
                           {"error_deg", JsonNumber(DegFromRad(r.zeros[k] - truth[i]))},
                           {"predicted_sd_deg", JsonNumber(DegFromRad(r.predicted_sd[k]))},
                           {"search_sd_deg", JsonNumber(DegFromRad(r.search_sd[k]))}});
  }
  nlohmann::json slopes = nlohmann::json::array();
  for (double v : r.slopes_px_per_rad) slopes.push_back(JsonNumber(v * (kPi / 180.0)));
  j["slopes_px_per_deg"] = slopes;
  nlohmann::json up = nlohmann::json::array();
  for (int u : r.upstream_joints) up.push_back("q0_" + std::to_string(u + 1));
  j["upstream_zeros"] = up;
  j["noise_px"] = JsonNumber(r.noise_px);
  j["images_per_configuration"] = r.images_per_configuration;
  j["fitted_discrepancy_max_px"] = JsonNumber(r.fitted_discrepancy_max_px);
  j["discrepancy_rms_px"] = JsonNumber(r.discrepancy_rms_px);
  j["discrepancy_max_px"] = JsonNumber(r.discrepancy_max_px);
  j["moves"] = r.moves;
  j["images"] = r.images;
  j["iterations"] = r.iterations;
  return j;
}

}  // namespace eyeinhand::cli
