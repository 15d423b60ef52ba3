// TARGET.json (the disk grid target) and the render truth file (docs/formats.md, "TARGET.json" and
// "Render truth"). Readers throw eyeinhand::InputError "FILE: field 'PATH': condition" (json_util.h).
//
// TARGET.json:
//   {"rows": 6, "cols": 8, "pitch": 32, "radius": 8, "origin": [0, 0],
//    "stage_z": [0, 50, 100, 150, 200], "units": "mm"}
// rows, cols: integers >= 1 (disks along y_o and x_o); pitch > 0 (centre-to-centre); radius with
// 0 < 2 radius < pitch; origin: the centre of disk (0, 0) in (x_o, y_o), default [0, 0]; stage_z:
// z_o of each stage position, at least one, default [0]; units: a label (default "mm"), all lengths
// in it. Disk (row, col) at stage s is centred at (origin.x + col pitch, origin.y + row pitch,
// stage_z[s]) (target/disk_grid.h).
//
// A "type" member chooses the target: "disks" (the grid above, the default when "type" is
// absent), "chessboard": {"type": "chessboard", "rows": R, "cols": C, "square": S, "units": U}
// with R x C inner corners (target/chessboard.h: corner (r, c) at (c S, r S, 0), the square
// diagonally outside corner (0, 0) black), "aprilgrid" or "circles-asymmetric" (below).
// Unknown members are errors.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/chessboard.h"
#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/render.h"
#include "eyeinhand/io/json_util.h"
#include "eyeinhand/target/aprilgrid.h"
#include "eyeinhand/target/circles_asymmetric.h"
#include "eyeinhand/target/disk_grid.h"

namespace eyeinhand {

DiskGridTarget TargetFromJson(const JsonField& root);

// TARGET.json of "type": "aprilgrid" (docs/formats.md): Kalibr's keys "tagRows", "tagCols",
// "tagSize", "tagSpacing" (all required), optional "units"; any other key is an error.
bool TargetIsAprilGrid(const JsonField& root);
AprilGridTarget AprilGridTargetFromJson(const JsonField& root);
// "type": "circles-asymmetric": "rows", "cols" (OpenCV's boardSize height, width), "spacing",
// "radius" (all required), optional "units"; any other key is an error.
bool TargetIsCirclesAsymmetric(const JsonField& root);
AsymmetricCircleGridTarget CirclesAsymmetricTargetFromJson(const JsonField& root);
DiskGridTarget ReadTarget(const std::string& path);
// Limits of TARGET.json (docs/formats.md): detection and rendering time grow with the disk count.
constexpr int kMaxTargetDisks = 10000;
constexpr std::size_t kMaxTargetStages = 1000;
nlohmann::json TargetToJson(const DiskGridTarget& target, const std::string& units = "mm");

// Disk or chessboard target ("type" absent or "disks", or "chessboard").
struct TargetSpec {
  enum class Type { kDisks, kChessboard };
  Type type = Type::kDisks;
  DiskGridTarget disks;
  ChessboardTarget chessboard;
  std::string units = "mm";
};
TargetSpec TargetSpecFromJson(const JsonField& root);
TargetSpec ReadTargetSpec(const std::string& path);
nlohmann::json ChessboardTargetToJson(const ChessboardTarget& target, const std::string& units = "mm");

// Per-image chessboard detection report for `eyeinhand detect` (docs/cli.md).
nlohmann::json ChessboardDetectionToJson(const ChessboardDetection& detection, const ChessboardTarget& target);

// Render truth: {"image": IMG, "image_size": [w, h], "stage": s, "camera": {...}, "pose": {...},
//  "target": {...}, "options": {...}, "disks": [{"row", "col", "object": [x, y, z],
//  "centre": [u, v], "area_centroid": [u, v], "area_px", "inside"}]}
// "centre" is Project(cam_from_object * centre) (what calibration needs); "area_centroid" the
// centroid of the projected disk (what an unbiased centre-of-gravity detector measures).
nlohmann::json RenderTruthToJson(const RenderResult& render, const Camera& camera,
                                 const Rigid3& cam_from_object, const DiskGridTarget& target, int stage,
                                 const RenderOptions& options, const std::string& image_name);

// Per-image detection summary for `eyeinhand detect --format json`: threshold, found, missing
// [[row, col], ...], rejected blobs with their reason.
nlohmann::json DetectionToJson(const DiskGridDetection& detection);

}  // namespace eyeinhand
