#include "eyeinhand/handeye/validation.h"

#include <gtest/gtest.h>

#include <random>

#include "handeye_test_util.h"

namespace eyeinhand {
namespace {

using namespace handeye_test;

TEST(ValidateChain, ZeroSpreadOnExactData) {
  std::mt19937 rng(21);
  const Scene s = MakeViewingScene(rng, 7);
  const ChainValidation v = ValidateChain(s.poses, s.wrist_from_cam, &s.camera);
  ASSERT_TRUE(v.IsUsable()) << v.message;
  ASSERT_EQ(v.poses.size(), 7u);
  EXPECT_LT(v.max_rotation_deg, 1e-9);
  EXPECT_LT(v.max_translation, 1e-9);
  EXPECT_LT(*v.rms_px, 1e-8);
  EXPECT_LT(TransErr(v.mean_base_from_object, s.base_from_object), 1e-9);
  for (const auto& p : v.poses) EXPECT_LT(TransErr(p.base_from_object, s.base_from_object), 1e-9);
}

TEST(ValidateChain, WrongHandEyeShowsSpread) {
  std::mt19937 rng(22);
  const Scene s = MakeViewingScene(rng, 7);
  Rigid3 wrong = s.wrist_from_cam;
  wrong.translation.x() += 5.0;
  const ChainValidation v = ValidateChain(s.poses, wrong, &s.camera);
  ASSERT_TRUE(v.IsUsable());
  // A wrist offset error e gives base_from_object errors R_A e: spread of the order of |e|.
  EXPECT_GT(v.max_translation, 1.0);
  EXPECT_LT(v.max_translation, 10.0 + 1e-9);
  EXPECT_GT(*v.rms_px, 1.0);
}

// A pose or hand-eye translation beyond kMaxHandEyeTranslation is bad input, not an infinite spread.
TEST(ValidateChain, HugeTranslationIsInvalidInput) {
  std::mt19937 rng(23);
  const Scene s = MakeViewingScene(rng, 7);
  Scene bad = s;
  bad.poses[2].base_from_wrist.translation.y() = 1e308;
  const ChainValidation v = ValidateChain(bad.poses, s.wrist_from_cam, &s.camera);
  EXPECT_EQ(v.status, Status::kInvalidInput);
  EXPECT_NE(v.message.find("pose 'p2': a base_from_wrist translation of 1e+308"), std::string::npos) << v.message;
  Rigid3 huge = s.wrist_from_cam;
  huge.translation.x() = -1e200;
  const ChainValidation w = ValidateChain(s.poses, huge, &s.camera);
  EXPECT_EQ(w.status, Status::kInvalidInput);
  EXPECT_NE(w.message.find("hand-eye translation"), std::string::npos) << w.message;
}

TEST(CrossValidate, ExactDataPredictsExactly) {
  std::mt19937 rng(23);
  const Scene s = MakeViewingScene(rng, 8);
  HandEyeOptions o;
  const CrossValidation cv = CrossValidateHandEye(s.poses, o, &s.camera);
  ASSERT_TRUE(cv.IsUsable()) << cv.message;
  ASSERT_EQ(cv.folds.size(), 2u);
  EXPECT_EQ(cv.folds[0].train.size(), 4u);
  EXPECT_LT(*cv.rms_px, 1e-6);
  EXPECT_LT(cv.rms_translation, 1e-6);
}

TEST(CrossValidate, PixelNoisePredictionNearNoiseLevel) {
  std::mt19937 rng(24);
  Scene s = MakeViewingScene(rng, 12);
  AddPixelNoise(&s, 0.5, rng);
  HandEyeOptions o;
  const CrossValidation cv = CrossValidateHandEye(s.poses, o, &s.camera);
  ASSERT_TRUE(cv.IsUsable()) << cv.message;
  // The prediction error is the noise (0.5 sqrt 2 px per point) plus the calibration error of the
  // other half: above the noise floor, well below a pixel more.
  EXPECT_GT(*cv.rms_px, 0.5 * std::sqrt(2.0) * 0.9);
  EXPECT_LT(*cv.rms_px, 0.5 * std::sqrt(2.0) + 1.0);
}

TEST(CrossValidate, TooFewPoses) {
  std::mt19937 rng(25);
  const Scene s = MakeViewingScene(rng, 5);
  const CrossValidation cv = CrossValidateHandEye(s.poses);
  EXPECT_EQ(cv.status, Status::kDegenerate);
  EXPECT_NE(cv.message.find("at least 6 poses"), std::string::npos);
}

}  // namespace
}  // namespace eyeinhand
