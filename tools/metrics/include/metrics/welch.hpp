#pragma once
// Welch's unequal-variance t-test, used by the reproduction script to compare converged
// training rewards between algorithms (the paper claims p < 0.05 for PER-MADDPG-GAT against
// each baseline).
#include <vector>

namespace metrics {

struct WelchResult {
  double mean_a = 0.0;
  double mean_b = 0.0;
  double var_a = 0.0;  // sample variance (n - 1 denominator)
  double var_b = 0.0;
  double t = 0.0;    // (mean_a - mean_b) / sqrt(var_a/n_a + var_b/n_b)
  double dof = 0.0;  // Welch–Satterthwaite degrees of freedom
  double p_two_sided = 1.0;
};

// Throws std::invalid_argument if a sample has fewer than 2 values, holds a non-finite value,
// or both samples have zero variance (t undefined).
WelchResult welchTTest(const std::vector<double>& a, const std::vector<double>& b);

// The converged value of a training curve: mean of the finite values in the last `fraction`
// (0, 1] of the entries (at least one entry). NaN when none is finite.
double tailMean(const std::vector<double>& y, double fraction);

}  // namespace metrics
