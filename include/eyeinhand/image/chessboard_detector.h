// Chessboard corners (target/chessboard.h) found, labelled and refined in a gray image.
//
// 1. Saddle response. The image is smoothed by a 5-tap binomial (sigma 1 px) and the Hessian H is
//    taken by central differences; R = Ixy^2 - Ixx Iyy = -det H is large and positive only where
//    the intensity is a saddle (an X-junction of four squares), zero along straight edges and
//    negative on blobs. Candidates are the 3 x 3 local maxima of R above a fraction of its maximum.
//    The two edge directions of a candidate are the null directions of the quadratic form
//    d^T H d (for I ~ (a.x)(b.x), H = a b^T + b a^T vanishes on d perpendicular to a or b), which
//    follow the edges under perspective skew.
// 2. Grid growth. A seed and its four nearest neighbours along its edge directions (opposite
//    saddle polarity, one edge direction pointing back) fix grid axes; the grid then grows by
//    predicting each unassigned position from assigned ones (linear extrapolation along a line or
//    the parallelogram rule) and taking the nearest candidate within 0.3 local spacings with the
//    polarity its parity demands and the point symmetry of an X-junction (an L-shaped outer
//    corner of the board is rejected). Several seeds are tried; the largest grid wins. A grid
//    larger than the board (grown onto outer L-corners or clutter) keeps the board-sized window,
//    in either orientation, that holds the most corners (ties: the larger summed response).
// 3. Labelling (docs/formats.md, "chessboard"): every proper labelling (rotation of the grid
//    indices, never a mirror: x_o along the columns and y_o along the rows must turn like the
//    image's x and y, i.e. z_o points away from the viewer) whose extents fit the board and whose
//    square (0, 0) is dark. For a partial view (allowed by the option) a side of the grid is the
//    board's border when the next line of corners would lie inside the image; the offsets follow
//    from the borders. When several labellings remain for a full view (the board's symmetry,
//    ChessboardTarget::AmbiguousLabellings) the one whose corner (0, 0) is nearest the image's
//    top-left is returned and `ambiguous` is set; a partial view with several is refused.
// 4. Subpixel refinement by a saddle model fitted to the raw pixels in a window centred on the
//    current estimate (radius R ~0.3 of the local spacing, 3-7 px; weights (1 - r^2/(R+1)^2)^2,
//    which fall smoothly to zero so that the sums over the pixel grid keep the symmetry of the
//    integrals whatever the subpixel phase; re-centred at every step):
//       I(x) = m + g.(x - c) + A B(n1.(x - p)) B(n2.(x - p)),
//       B(d) = int_{d-1/2}^{d+1/2} erf(t / w) dt   (an edge blurred by a Gaussian of sd w / sqrt 2,
//                                                   averaged over the pixel along its normal),
//    with p the corner, n_k = (cos t_k, sin t_k) the normals of the two edge lines, A the half
//    contrast, w the edge width and g an illumination gradient about the window centre c:
//    9 parameters, Levenberg-Marquardt in float over arrays of the window's pixels. For
//    perpendicular edges the product is the blurred, pixel-averaged junction exactly, and it tends
//    to the area-sampled ramp as w -> 0, so sharp edges aligned with the pixel rows are not
//    biased by a profile that cannot represent them. The junction and the model are both symmetric
//    under the point reflection through p (the linear term aside, which is modelled), so p is not
//    biased by the angle between the edges. Covariance of p: sigma^2 [(J^T W J)^-1 J^T W^2 J
//    (J^T W J)^-1]_pp with sigma^2 the weighted residual variance, so it grows with noise, blur and
//    model misfit.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "eyeinhand/image/gray_image.h"
#include "eyeinhand/target/chessboard.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

struct ChessboardDetectorOptions {
  bool allow_partial = false;  // accept a part of the board whose labels its borders fix
  int min_partial_corners = 4;
  // Candidates: local maxima of R above this fraction of the image's largest R.
  double min_response_fraction = 0.03;
  int max_seeds = 12;
  int refine_radius_px = 0;    // subpixel window radius; 0 = from the local spacing (3-9 px)
  int max_refine_iterations = 20;

  bool IsValid(std::string* why = nullptr) const;
};

struct ChessboardCorner {
  int row = 0, col = 0;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // px^2, from the local fit
  double contrast = 0.0;     // |2 A|, grey levels of the image
  double edge_width = 0.0;   // Gaussian blur sd of the edges (w / sqrt 2 of the model), px
  bool refined = false;      // the fit converged (else px is the saddle-response estimate)
};

struct ChessboardDetection : ResultStatus {
  std::vector<ChessboardCorner> corners;  // labelled corners, sorted row-major
  int candidates = 0;                    // saddle points considered
  int grid_rows = 0, grid_cols = 0;      // extent of the grown grid (along the board's rows/cols)
  bool partial = false;                  // fewer corners than the board has
  bool ambiguous = false;                // the board's symmetry leaves labellings that look alike
  int labellings = 0;                    // labellings consistent with the image
  // Quality: corner standard deviations (sqrt of the larger covariance eigenvalue), px.
  double median_sd_px = 0.0, max_sd_px = 0.0;
};

ChessboardDetection DetectChessboard(const GrayImage& image, const ChessboardTarget& target,
                                     const ChessboardDetectorOptions& options = {});

// Subpixel refinement alone (step 4) of a corner near `initial` with window radius `radius_px`.
// Exposed for tests and benchmarks; false if the fit does not converge inside the window.
bool RefineChessboardCorner(const GrayImage& image, const Eigen::Vector2d& initial, int radius_px,
                            ChessboardCorner* corner, int max_iterations = 20);

}  // namespace eyeinhand
