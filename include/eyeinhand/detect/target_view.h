// Detection to a View: the pixel detector's output (image/) labelled with the target's object
// points (target/), one image of one stage position, for the CLI and the demo. One function per
// target type lives here, the bridge between image/ and the solvers.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "eyeinhand/image/chessboard_detector.h"
#include "eyeinhand/image/disk_detector.h"
#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/target/chessboard.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

// ---- disk grid (target/disk_grid.h, image/disk_detector.h) ----
struct ViewDetection : ResultStatus {
  View view;                                // found disks only, row-major
  std::vector<std::pair<int, int>> missing; // (row, col) of the disks not found
  DiskGridDetection detection;              // the detector's full output (blobs, threshold)
};

// Detects and identifies the target's rows x cols disks; object points are the disk centres at
// stage position `stage` (target.Centre(stage, row, col)).
ViewDetection DetectTargetView(const GrayImage& image, const DiskGridTarget& target, int stage,
                               const std::string& name, const DiskDetectorOptions& options = {});

// ---- chessboard (target/chessboard.h, image/chessboard_detector.h) ----
struct ChessboardViewDetection : ResultStatus {
  View view;                      // the labelled corners, row-major; image_cov from the local fit
  ChessboardDetection detection;  // the detector's full output
};

// Detects the board; object points are target.Corner(row, col). A corner whose subpixel fit did
// not converge keeps its saddle estimate without image_cov.
ChessboardViewDetection DetectChessboardView(const GrayImage& image, const ChessboardTarget& target,
                                             const std::string& name,
                                             const ChessboardDetectorOptions& options = {});

}  // namespace eyeinhand
