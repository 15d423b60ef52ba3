// The simulation study of RR-0994 §3.2-3.5 (Tables 3.1, 3.2, 3.3): image points of a known target
// are computed from a true model, perturbed by white uniform noise of maximum amplitude eps
// (0.5, 1, 1.5, 2 px), and the model is estimated again, 100 trials per noise level; mean, standard
// deviation, min and max of every parameter are reported.
//
//  * Table 3.1: Lagrange method (3.6)-(3.14), CalibrateLinear.
//  * Table 3.2: nonlinear method (3.15) with Kd free, CalibrateCamera.
//  * Table 3.3: pose only with known intrinsics, Lagrange (3.16) and nonlinear.
//
// Two things the report leaves open are options here (docs/simulation.md): the target's grid pitch
// and placement (Rr0994Scene) and what "uniform noise of maximum amplitude eps" means
// (NoiseConvention). Each table also carries the Cramer-Rao standard deviation of every parameter
// for the chosen geometry and noise, and the report's own numbers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eyeinhand/camera/camera.h"
#include "eyeinhand/geometry/rigid3.h"
#include "eyeinhand/target/disk_grid.h"
#include "eyeinhand/target/view.h"
#include "eyeinhand/util/progress.h"
#include "eyeinhand/util/random.h"
#include "eyeinhand/util/status.h"

namespace eyeinhand {

enum class NoiseConvention {
  kPlusMinusHalfEps,  // uniform in [-eps/2, +eps/2] (total width eps); sigma = eps / sqrt(12)
  kPlusMinusEps,      // uniform in [-eps, +eps] (|noise| <= eps);      sigma = eps / sqrt(3)
};
// "half" / "full"
std::string NoiseConventionName(NoiseConvention noise);
double NoiseSigma(NoiseConvention noise, double eps);

enum class StudyTableId { kTable31Lagrange, kTable32Nonlinear, kTable33Lagrange, kTable33Nonlinear };
std::string StudyTableTitle(StudyTableId id);

// One printed row of the report: parameter name (Xc, Yc, Fx, Fy, Kd*1e6, Xo, Yo, Zo, Tx, Ty, Tz).
struct ReportRow {
  const char* name;
  double mean, sd, min, max;
};
struct ReportBlock {
  double eps;
  std::vector<ReportRow> rows;
};
// The report's numbers, RR-0994 Tables 3.1-3.3.
const std::vector<ReportBlock>& ReportTable(StudyTableId id);

// The true model of the report's ch. 3 simulation (§3.2) and the grid of the study: camera, pose
// and target of target/rr0994_setups.h (Rr0994SimulationCamera, CalibrationStudyCamFromObject,
// CalibrationStudyTarget: 240 points at 5 stage positions, all inside 256 x 256).
struct Rr0994Scene {
  Camera camera;
  Rigid3 cam_from_object;
  DiskGridTarget target;

  // All target centres with their exact (noise-free) pixels: one view.
  std::vector<PointObservation> ExactObservations() const;
};
// The scene of the study (docs/simulation.md explains the choice of the grid).
Rr0994Scene DefaultRr0994Scene();

struct StudyOptions {
  int trials = 100;
  Seed seed = 1;
  std::vector<double> eps = {0.5, 1.0, 1.5, 2.0};
  NoiseConvention noise = NoiseConvention::kPlusMinusHalfEps;
  // Called after each trial: done = trials finished over all noise levels, total = trials * levels.
  ProgressCallback progress;
  bool IsValid(std::string* why = nullptr) const;
};

struct ParameterSummary {
  std::string name;      // as in ReportRow
  double truth = 0.0;
  double mean = 0.0, sd = 0.0, min = 0.0, max = 0.0;
  double crlb_sd = 0.0;  // Cramer-Rao standard deviation for this geometry and noise
  double mean_reported_sd = -1.0;  // mean of the per-trial sd from the covariance; -1 if none
};

struct StudyBlock {
  double eps = 0.0;
  double noise_sigma = 0.0;  // per coordinate
  int trials = 0;
  int failures = 0;          // trials whose estimate was not usable (excluded from the statistics)
  std::vector<ParameterSummary> params;
  // samples[k][p]: value of parameter p in successful trial k (for tests and plots).
  std::vector<std::vector<double>> samples;
};

struct StudyTable : ResultStatus {
  StudyTableId id;
  std::string title;
  NoiseConvention noise;
  std::vector<StudyBlock> blocks;
};

// Runs one table (kInvalidInput with the reason, and no blocks, for options that fail IsValid).
// Deterministic for given options (the noise stream depends only on the seed, the
// noise level index and the trial, so Tables 3.1/3.2 and both halves of 3.3 see the same noise).
StudyTable RunStudyTable(StudyTableId id, const Rr0994Scene& scene, const StudyOptions& options);

}  // namespace eyeinhand
