// The numeric parts of the plots: tick choice, labels, smoothing, mean +- std bands.
#include <gtest/gtest.h>

#include <cmath>

#include "plot/axes.hpp"
#include "plot/figures.hpp"

TEST(NiceTicks, UsesOneTwoFiveStepsInsideTheRange) {
  const auto a = plot::niceTicks(0.0, 1.0, 5);
  ASSERT_EQ(a.size(), 6u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], 0.2 * static_cast<double>(i), 1e-12);
  EXPECT_EQ(plot::niceTicks(-3.0, 3.0, 6), (std::vector<double>{-3, -2, -1, 0, 1, 2, 3}));
  const auto t = plot::niceTicks(0.013, 0.31, 6);
  EXPECT_DOUBLE_EQ(plot::niceStep(0.013, 0.31, 6), 0.05);
  EXPECT_NEAR(t.front(), 0.05, 1e-12);
  EXPECT_NEAR(t.back(), 0.3, 1e-12);
}

TEST(NiceTicks, DegenerateRangeStillGivesTicks) {
  EXPECT_FALSE(plot::niceTicks(2.0, 2.0).empty());
}

TEST(FormatTick, DecimalsFollowTheStepAndLargeValuesGetSuffixes) {
  EXPECT_EQ(plot::formatTick(0.25, 0.05, 0.3), "0.25");
  EXPECT_EQ(plot::formatTick(0.2, 0.05, 0.3), "0.20");
  EXPECT_EQ(plot::formatTick(2.0, 1.0, 3.0), "2");
  EXPECT_EQ(plot::formatTick(250000.0, 50000.0, 300000.0), "250k");
  EXPECT_EQ(plot::formatTick(1500000.0, 500000.0, 3e6), "1.5M");
}

TEST(MovingAverage, CentredWindowTruncatedAtTheEnds) {
  const auto y = plot::movingAverage({0, 3, 6, 9, 12}, 3);
  EXPECT_EQ(y, (std::vector<double>{1.5, 3, 6, 9, 10.5}));
}

TEST(MovingAverage, SkipsNan) {
  const auto y = plot::movingAverage({1.0, NAN, 3.0}, 3);
  EXPECT_DOUBLE_EQ(y[1], 2.0);
}

TEST(MeanStdBand, MeanAndSampleStdOverSeeds) {
  // Three seeds, constant 1, 2, 6: mean 3, sample std sqrt(((4 + 1 + 9) / 2)) = sqrt(7).
  std::vector<plot::SeedCurve> seeds = {{{0, 10}, {1, 1}}, {{0, 10}, {2, 2}}, {{0, 10}, {6, 6}}};
  const auto b = plot::meanStdBand(seeds, 1, 11);
  ASSERT_EQ(b.x.size(), 11u);
  EXPECT_DOUBLE_EQ(b.x[5], 5.0);
  EXPECT_DOUBLE_EQ(b.mean[5], 3.0);
  EXPECT_NEAR(b.std[5], std::sqrt(7.0), 1e-12);
  EXPECT_EQ(b.count[5], 3);
}

TEST(MeanStdBand, InterpolatesAndUsesOnlyCoveringSeeds) {
  // Seed B stops at x = 5: beyond that the mean is seed A's alone and there is no band.
  std::vector<plot::SeedCurve> seeds = {{{0, 10}, {0, 10}}, {{0, 5}, {2, 2}}};
  const auto b = plot::meanStdBand(seeds, 1, 11);
  EXPECT_DOUBLE_EQ(b.mean[2], (2.0 + 2.0) / 2.0);  // A interpolates to 2 at x = 2
  EXPECT_EQ(b.count[8], 1);
  EXPECT_DOUBLE_EQ(b.mean[8], 8.0);
  EXPECT_TRUE(std::isnan(b.std[8]));
}
