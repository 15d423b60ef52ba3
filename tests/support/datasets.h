// Readers of the plain-text calibration datasets published with other tools (../shared/data,
// INDEX.md), used by the golden tests and benchmarks. The data is never copied into the repository.
//
//  * Zhang (1998): Model.txt + data1..5.txt, 64 lines of 8 numbers = 256 corners (x1 y1 .. x4 y4),
//    the model plane in inches (z = 0), the image corners in pixels, point for point.
//  * Willson's Tsai code (v3.0b3): ncc_cd.dat / cc_cd.dat, lines "xw yw zw Xf Yf" (mm, pixels);
//    ncc_cpcc.dat / cc_cpcc.dat, 19 numbers of a calibrated Tsai camera (WillsonTsaiCamera).
//  * Heikkila's cademo_data*.txt: lines "X Y Z u v" (mm, pixels).
//  * OpenCV's legacy calib1.dat (opencv_extra): image size, grid, views, object and image blocks,
//    then Bouguet's expected result (fc, cc, kc, R, T, standard deviations, pixel error).
//
// Errors: InputError("FILE: condition"), one line (a missing file, a non-number, a wrong count).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/view.h"

namespace eyeinhand {

// Every whitespace-separated number of a text file, in order (CRLF accepted). Reading stops at the
// first token that is not a number when `stop_at_text` is true (e.g. a trailing comment), otherwise
// such a token is an InputError.
std::vector<double> ReadNumbers(const std::filesystem::path& file, bool stop_at_text = false);

// Zhang: one View per data file (named after the file stem), the model corners with z = 0.
std::vector<View> ReadZhangDataset(const std::filesystem::path& model_file,
                                   const std::vector<std::filesystem::path>& data_files);

// One View from a table of 5 columns "x y z u v" (Willson's *_cd.dat, Heikkila's cademo_*.txt).
View ReadXyzUvTable(const std::filesystem::path& file);

// Willson's dump_cp_cc_data order: the camera constants and a calibrated Tsai model.
//   x_c = R x_w + T,  Xu = f x_c / z_c,  Xu = Xd (1 + kappa1 Rd^2),  Xf = sx Xd / dpx + Cx,
//   Yf = Yd / dpy + Cy,  R = Rz(Rz) Ry(Ry) Rx(Rx) (WillsonRotation).
struct WillsonTsaiCamera {
  double ncx = 0, nfx = 0, dx = 0, dy = 0, dpx = 0, dpy = 0;  // sel, pix, mm/sel, mm/sel, mm/pix
  double cx = 0, cy = 0, sx = 1, f = 0, kappa1 = 0;           // pix, pix, -, mm, 1/mm^2
  Eigen::Vector3d t = Eigen::Vector3d::Zero();                // mm
  Eigen::Vector3d r = Eigen::Vector3d::Zero();                // Rx, Ry, Rz [rad]
  double p1 = 0, p2 = 0;

  Rigid3 CamFromWorld() const;
  // Pinhole part in pixels: Fx = f sx / dpx, Fy = f / dpy.
  double Fx() const { return f * sx / dpx; }
  double Fy() const { return f / dpy; }
  // Image of a world point (Newton inversion of the distortion on the distorted side); false when
  // behind the camera or the inversion fails.
  bool Project(const Eigen::Vector3d& x_world, Eigen::Vector2d* pixel) const;
};
WillsonTsaiCamera ReadWillsonTsaiCamera(const std::filesystem::path& file);
// Willson's cal_tran.c rotation matrix: R = Rz(gamma) Ry(beta) Rx(alpha), alpha = Rx etc.
Eigen::Matrix3d WillsonRotation(double rx, double ry, double rz);

// OpenCV's calib1.dat with the expected (Bouguet toolbox) result.
struct OpenCvCalib1Dataset {
  int width = 0, height = 0;
  int grid_cols = 0, grid_rows = 0;
  std::vector<View> views;
  Eigen::Vector2d fc = Eigen::Vector2d::Zero();  // fx, fy
  Eigen::Vector2d cc = Eigen::Vector2d::Zero();  // cx, cy
  Eigen::Vector4d kc = Eigen::Vector4d::Zero();  // k1, k2, p1, p2
  // cam_from_object of each view: the printed 3x3 blocks TRANSPOSED (INDEX.md), and T.
  std::vector<Rigid3> cam_from_object;
  // The 18 + 6 n numbers after T (OpenCV's stdDeviations order: fx fy cx cy k1 k2 p1 p2 k3 ...
  // then (rvec, tvec) per view).
  std::vector<double> stddev;
  Eigen::Vector2d pixel_error = Eigen::Vector2d::Zero();
};
OpenCvCalib1Dataset ReadOpenCvCalib1(const std::filesystem::path& file);

}  // namespace eyeinhand
