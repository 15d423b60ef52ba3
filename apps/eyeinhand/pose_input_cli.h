// `handeye --poses-format visp|moveit|csv|tum`: hand-eye poses from the files users have instead of
// DATA.json (io/pose_formats.h; docs/cli.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "command.h"
#include "eyeinhand/io/pose_formats.h"

namespace eyeinhand::cli {

inline void AddPoseInputOptions(CLI::App& sub, PoseInputOptions* o) {
  sub.add_option("--poses-format", o->format, "read the poses from visp | moveit | csv | tum files (no DATA.json)")
      ->check(CLI::IsMember({"visp", "moveit", "csv", "tum"}));
  sub.add_option("--robot-poses", o->robot_poses,
                 "visp: base_from_wrist pattern with %d (pose_fPe_%d.yaml); csv/tum: the robot's pose stream");
  sub.add_option("--camera-poses", o->camera_poses,
                 "visp: cam_from_object pattern with %d (pose_cPo_%d.yaml); csv/tum: the camera's pose stream");
  sub.add_option("--poses", o->poses, "moveit: pose_samples.json");
  sub.add_option("--poses-scale", o->scale, "multiply the files' translations (e.g. 1000: m -> mm)")->capture_default_str();
  sub.add_flag("!--camera-stream-is-cam-from-object", o->camera_stream_is_object_from_cam,
               "csv/tum: the camera stream gives cam_from_object (default: the camera's pose in the target)");
  sub.add_option("--time-offset", o->time_offset, "csv/tum: seconds added to the camera stream's times, or auto")
      ->capture_default_str();
  sub.add_option("--max-gap", o->max_gap, "csv/tum: no interpolation across a larger gap (s)")->capture_default_str();
  sub.add_option("--max-poses", o->max_poses, "csv/tum: thin the aligned pairs evenly to at most this many")
      ->capture_default_str();
}

}  // namespace eyeinhand::cli
