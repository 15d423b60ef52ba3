#include "eyeinhand/sim/rr0994_study.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eyeinhand {
namespace {

const ParameterSummary& Param(const StudyBlock& b, const std::string& name) {
  for (const auto& p : b.params)
    if (p.name == name) return p;
  throw std::runtime_error("no parameter " + name);
}

StudyOptions Options(int trials, std::vector<double> eps) {
  StudyOptions o;
  o.trials = trials;
  o.eps = std::move(eps);
  o.seed = 7;
  return o;
}

TEST(Rr0994Study, DefaultSceneHas240PointsInsideTheImage) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  const auto obs = scene.ExactObservations();
  ASSERT_EQ(obs.size(), 240u);
  for (const auto& o : obs) {
    EXPECT_GE(o.image.x(), 0.0);
    EXPECT_GE(o.image.y(), 0.0);
    EXPECT_LE(o.image.x(), 255.0);
    EXPECT_LE(o.image.y(), 255.0);
  }
}

TEST(Rr0994Study, ReportTablesTranscribed) {
  // Spot checks against the printed tables (RR-0994 p. 19, 21, 25).
  const auto& t31 = ReportTable(StudyTableId::kTable31Lagrange);
  ASSERT_EQ(t31.size(), 4u);
  EXPECT_EQ(t31[0].eps, 0.5);
  EXPECT_STREQ(t31[0].rows[2].name, "Fx");
  EXPECT_DOUBLE_EQ(t31[0].rows[2].mean, 399.545);
  EXPECT_DOUBLE_EQ(t31[3].rows[6].mean, 487.276);  // Zo at eps = 2
  const auto& t32 = ReportTable(StudyTableId::kTable32Nonlinear);
  EXPECT_EQ(t32[0].rows.size(), 11u);
  EXPECT_DOUBLE_EQ(t32[1].rows[7].sd, 1.99);  // Zo sd at eps = 1
  const auto& t33 = ReportTable(StudyTableId::kTable33Nonlinear);
  EXPECT_DOUBLE_EQ(t33[3].rows[2].mean, 500.025);
  EXPECT_DOUBLE_EQ(ReportTable(StudyTableId::kTable33Lagrange)[3].rows[2].sd, 3.80);
}

TEST(Rr0994Study, NoiseFreeTrialsRecoverTheTruthExactly) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  for (auto id : {StudyTableId::kTable31Lagrange, StudyTableId::kTable32Nonlinear,
                  StudyTableId::kTable33Lagrange, StudyTableId::kTable33Nonlinear}) {
    const StudyTable t = RunStudyTable(id, scene, Options(2, {0.0}));
    ASSERT_EQ(t.blocks[0].failures, 0);
    for (const auto& p : t.blocks[0].params)
      EXPECT_NEAR(p.mean, p.truth, 1e-9 * std::max(1.0, std::abs(p.truth))) << t.title << " " << p.name;
  }
}

TEST(Rr0994Study, InvalidOptionsAreReportedByStatus) {
  StudyOptions bad = Options(0, {1.0});
  std::string why;
  ASSERT_FALSE(bad.IsValid(&why));
  const StudyTable t = RunStudyTable(StudyTableId::kTable31Lagrange, DefaultRr0994Scene(), bad);
  EXPECT_EQ(t.status, Status::kInvalidInput);
  EXPECT_NE(t.message.find(why), std::string::npos) << t.message;
  EXPECT_TRUE(t.blocks.empty());
  EXPECT_TRUE(RunStudyTable(StudyTableId::kTable31Lagrange, DefaultRr0994Scene(), Options(2, {0.0}))
                  .IsUsable());
}

TEST(Rr0994Study, DeterministicForASeed) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  const StudyTable a = RunStudyTable(StudyTableId::kTable32Nonlinear, scene, Options(5, {1.0}));
  const StudyTable b = RunStudyTable(StudyTableId::kTable32Nonlinear, scene, Options(5, {1.0}));
  StudyOptions other = Options(5, {1.0});
  other.seed = 8;
  const StudyTable c = RunStudyTable(StudyTableId::kTable32Nonlinear, scene, other);
  EXPECT_EQ(a.blocks[0].samples, b.blocks[0].samples);
  EXPECT_NE(a.blocks[0].samples, c.blocks[0].samples);
}

// With N = 2000 trials the sample sd has a relative standard error of 1/sqrt(2(N-1)) = 1.6%, so
// a 10% tolerance on sd ratios is > 6 standard errors; the mean is compared with 3 sd / sqrt(N).
constexpr int kTrials = 2000;

TEST(Rr0994Study, NonlinearIsUnbiasedEfficientAndItsReportedSdIsHonest) {
  const Rr0994Scene scene = DefaultRr0994Scene();
  for (auto id : {StudyTableId::kTable32Nonlinear, StudyTableId::kTable33Nonlinear}) {
    const StudyTable t = RunStudyTable(id, scene, Options(kTrials, {1.0, 2.0}));
    for (const StudyBlock& b : t.blocks) {
      EXPECT_EQ(b.failures, 0);
      for (const ParameterSummary& p : b.params) {
        const std::string what = t.title + " eps " + std::to_string(b.eps) + " " + p.name;
        EXPECT_LT(std::abs(p.mean - p.truth), 3.0 * p.sd / std::sqrt(kTrials)) << what;
        EXPECT_NEAR(p.sd / p.crlb_sd, 1.0, 0.10) << what;
        EXPECT_NEAR(p.mean_reported_sd / p.sd, 1.0, 0.10) << what;
      }
    }
  }
}

TEST(Rr0994Study, LagrangeBiasGrowsWithTheSquareOfTheNoise) {
  // RR-0994 Table 3.1: Fx, Fy and Zo are biased low, increasingly with the noise. The bias of a
  // linear least-squares estimator with noise in the design matrix is proportional to sigma^2:
  // doubling eps multiplies it by 4.
  const Rr0994Scene scene = DefaultRr0994Scene();
  const StudyTable t = RunStudyTable(StudyTableId::kTable31Lagrange, scene, Options(kTrials, {1.0, 2.0}));
  for (const char* name : {"Fx", "Fy", "Zo"}) {
    const ParameterSummary& p1 = Param(t.blocks[0], name);
    const ParameterSummary& p2 = Param(t.blocks[1], name);
    const double bias1 = p1.mean - p1.truth, bias2 = p2.mean - p2.truth;
    // Significant (many standard errors) and negative, as in the report.
    EXPECT_LT(bias1, -5.0 * p1.sd / std::sqrt(kTrials)) << name;
    EXPECT_LT(bias2, -5.0 * p2.sd / std::sqrt(kTrials)) << name;
    // Ratio 4 up to the standard errors of both biases (propagated, 4 sigma) and an O(eps^4) term.
    const double se = 4.0 * std::hypot(p2.sd / std::sqrt(kTrials) / bias1,
                                       4.0 * p1.sd / std::sqrt(kTrials) / bias1);
    EXPECT_NEAR(bias2 / bias1, 4.0, se + 0.4) << name;
  }
}

}  // namespace
}  // namespace eyeinhand
