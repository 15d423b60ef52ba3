#include <gtest/gtest.h>

#include <vector>

#include "eyeinhand/sim/rr0994_study.h"

namespace eyeinhand {
namespace {

TEST(StudyProgress, EveryTrialReportedOnceInOrder) {
  StudyOptions options;
  options.trials = 7;
  options.eps = {0.5, 2.0};
  std::vector<std::pair<long, long>> calls;
  options.progress = [&](long done, long total) { calls.emplace_back(done, total); };
  const StudyTable t = RunStudyTable(StudyTableId::kTable31Lagrange, DefaultRr0994Scene(), options);
  ASSERT_EQ(t.blocks.size(), 2u);
  ASSERT_EQ(calls.size(), 14u);
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].first, static_cast<long>(i) + 1);
    EXPECT_EQ(calls[i].second, 14);
  }
  // The callback does not change the result.
  StudyOptions silent = options;
  silent.progress = nullptr;
  const StudyTable u = RunStudyTable(StudyTableId::kTable31Lagrange, DefaultRr0994Scene(), silent);
  EXPECT_EQ(u.blocks[1].params[0].mean, t.blocks[1].params[0].mean);
}

}  // namespace
}  // namespace eyeinhand
