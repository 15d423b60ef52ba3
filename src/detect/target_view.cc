#include "eyeinhand/detect/target_view.h"

namespace eyeinhand {

ViewDetection DetectTargetView(const GrayImage& image, const DiskGridTarget& target, int stage,
                               const std::string& name, const DiskDetectorOptions& options) {
  ViewDetection out;
  out.view.name = name;
  if (stage < 0 || stage >= static_cast<int>(target.stage_z.size())) {
    out.message = "stage " + std::to_string(stage) + " out of range (the target has " +
                  std::to_string(target.stage_z.size()) + " stage positions)";
    return out;
  }
  out.detection = DetectDiskGrid(image, target.rows, target.cols, options);
  out.status = out.detection.status;
  out.message = out.detection.message;
  if (!out.detection.IsUsable()) return out;
  for (const GridDisk& g : out.detection.grid) {
    if (!g.found) {
      out.missing.emplace_back(g.row, g.col);
      continue;
    }
    PointObservation p;
    p.object = target.Centre(stage, g.row, g.col);
    p.image = g.image;
    out.view.points.push_back(p);
  }
  return out;
}

ChessboardViewDetection DetectChessboardView(const GrayImage& image, const ChessboardTarget& target,
                                             const std::string& name, const ChessboardDetectorOptions& options) {
  ChessboardViewDetection out;
  out.view.name = name;
  out.detection = DetectChessboard(image, target, options);
  out.status = out.detection.status;
  out.message = out.detection.message;
  if (!out.detection.IsUsable()) return out;
  for (const ChessboardCorner& c : out.detection.corners) {
    PointObservation p;
    p.object = target.Corner(c.row, c.col);
    p.image = c.px;
    if (c.refined) p.image_cov = c.covariance;
    out.view.points.push_back(p);
  }
  return out;
}

}  // namespace eyeinhand
