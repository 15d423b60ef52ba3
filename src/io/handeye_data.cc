// The step after reading DATA.json: cam_from_object of the poses given by image points only
// (io/handeye_json.h EstimateMissingCamFromObject).
#include <algorithm>
#include <string>

#include "eyeinhand/calib/calibrate.h"
#include "eyeinhand/io/handeye_json.h"
#include "eyeinhand/util/error.h"

namespace eyeinhand {

void EstimateMissingCamFromObject(HandEyeData* data) {
  for (size_t i = 0; i < data->poses.size(); ++i) {
    HandEyePose& p = data->poses[i];
    if (p.cam_from_object) continue;
    const std::string field = "poses[" + std::to_string(i) + "].points";
    if (!data->camera || p.points.empty())
      throw InputError(FieldMessage(data->file, field, "no cam_from_object, and no camera and points to estimate it"));
    const PoseResult pr = EstimatePose(*data->camera, p.points);
    if (!pr.IsUsable())
      throw InputError(FieldMessage(data->file, field, "cannot estimate cam_from_object from the points: " + pr.message));
    p.cam_from_object = pr.cam_from_object;
    ++data->num_from_points;
    data->max_pose_rms_px = std::max(data->max_pose_rms_px, pr.rms_px);
  }
}

}  // namespace eyeinhand
