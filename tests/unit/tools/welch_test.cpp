// Welch's t-test against values computed by hand (t, Welch–Satterthwaite dof) and by direct
// numerical integration of the Student t density (p); the second case is the worked example
// on Wikipedia's "Welch's t-test" page (t = -2.46, dof = 24.99, p = 0.021).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "metrics/welch.hpp"

TEST(Welch, SmallSamplesMatchHandValues) {
  // means 3 and 6, variances 2.5 and 10: t = -3 / sqrt(0.5 + 2) , dof = 6.25 / 1.0625.
  const auto r = metrics::welchTTest({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  EXPECT_DOUBLE_EQ(r.mean_a, 3.0);
  EXPECT_DOUBLE_EQ(r.var_b, 10.0);
  EXPECT_NEAR(r.t, -3.0 / std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(r.dof, 6.25 / 1.0625, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 0.107531194931, 1e-9);
}

TEST(Welch, WikipediaExampleOne) {
  const auto r = metrics::welchTTest(
      {27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4},
      {27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4});
  EXPECT_NEAR(r.t, -2.45535639829, 1e-9);
  EXPECT_NEAR(r.dof, 24.9885292902, 1e-8);
  EXPECT_NEAR(r.p_two_sided, 0.0213780014629, 1e-9);
}

TEST(Welch, SwappingTheSamplesFlipsTOnly) {
  const auto ab = metrics::welchTTest({1.0, 2.0, 4.0}, {3.0, 5.0, 9.0, 11.0});
  const auto ba = metrics::welchTTest({3.0, 5.0, 9.0, 11.0}, {1.0, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(ab.t, -ba.t);
  EXPECT_DOUBLE_EQ(ab.dof, ba.dof);
  EXPECT_DOUBLE_EQ(ab.p_two_sided, ba.p_two_sided);
}

TEST(Welch, OneConstantSampleStillWorks) {
  // var_b = 0: dof = n_a - 1 exactly (here 2), where p = 1 - |t| / sqrt(2 + t^2).
  const auto r = metrics::welchTTest({1.0, 2.0, 3.0}, {0.0, 0.0});
  EXPECT_NEAR(r.dof, 2.0, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 1.0 - std::fabs(r.t) / std::sqrt(2.0 + r.t * r.t), 1e-12);
}

TEST(Welch, RejectsTooFewValuesNanAndZeroVariance) {
  EXPECT_THROW(metrics::welchTTest({1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(metrics::welchTTest({1.0, NAN}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(metrics::welchTTest({1.0, 1.0}, {2.0, 2.0}), std::invalid_argument);
}

TEST(TailMean, AveragesTheLastFractionOfTheEntries) {
  const std::vector<double> y = {0, 0, 0, 0, 0, 0, 0, 0, 4, 6};
  EXPECT_DOUBLE_EQ(metrics::tailMean(y, 0.2), 5.0);
  EXPECT_DOUBLE_EQ(metrics::tailMean(y, 0.01), 6.0) << "at least one entry";
  EXPECT_DOUBLE_EQ(metrics::tailMean(y, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(metrics::tailMean({1.0, NAN}, 1.0), 1.0);
  EXPECT_THROW(metrics::tailMean(y, 0.0), std::invalid_argument);
}
