#pragma once
// Finite-difference gradient check helpers: loss L = sum(c .* y) with fixed random c, so
// dL/dy = c; analytic gradients come from backward(c), numeric ones from central
// differences in float32 with the loss summed in double. eps = 1e-3: larger steps cross
// ReLU kinks often enough to fail (measured: 3e-3 gave 10 % errors on one unit).
#include <trainer/params.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace trainer::test {

inline Mat randomMat(int rows, int cols, Rng& rng, float scale = 1.0f) {
  std::normal_distribution<float> n(0.0f, scale);
  Mat m(rows, cols);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

inline double dotLoss(const Mat& y, const Mat& c) {
  double s = 0.0;
  for (int i = 0; i < y.size(); ++i)
    s += static_cast<double>(y.data()[i]) * static_cast<double>(c.data()[i]);
  return s;
}

/// True when the one-sided slopes disagree: a ReLU kink lies inside [x - eps, x + eps], where
/// the central difference is not the derivative. Such points are skipped (and counted).
inline bool crossesKink(double lp, double l0, double lm, float eps) {
  const double fwd = (lp - l0) / static_cast<double>(eps);
  const double bwd = (l0 - lm) / static_cast<double>(eps);
  return std::fabs(fwd - bwd) > 3e-3 + 0.01 * std::fabs(fwd + bwd);
}

/// Compares grads() of p (already filled by backward) with central differences of loss()
/// over every parameter (or a strided subset when there are many). Returns the number
/// of parameters checked.
inline int expectParamGradsMatch(ParamSet& p, const std::function<double()>& loss,
                                 float eps = 1e-3f, double abs_tol = 2e-3, double rel_tol = 2e-2) {
  const FloatBuffer analytic = p.grads();
  auto& w = p.values();
  const std::size_t stride = w.size() > 600 ? w.size() / 600 : 1;
  int checked = 0;
  int bad = 0;
  int skipped = 0;
  for (std::size_t i = 0; i < w.size(); i += stride) {
    const float orig = w[i];
    const double l0 = loss();
    w[i] = orig + eps;
    const double lp = loss();
    w[i] = orig - eps;
    const double lm = loss();
    w[i] = orig;
    if (crossesKink(lp, l0, lm, eps)) {
      ++skipped;
      continue;
    }
    const double numeric = (lp - lm) / (2.0 * static_cast<double>(eps));
    const double err = std::fabs(numeric - static_cast<double>(analytic[i]));
    if (err > abs_tol + rel_tol * std::fabs(numeric)) {
      ++bad;
      ADD_FAILURE() << "param " << i << ": analytic " << analytic[i] << " numeric " << numeric;
      if (bad > 5) break;
    }
    ++checked;
  }
  // A kink may be crossed now and then; many skips would hide a real bug.
  EXPECT_LE(skipped, checked / 10 + 1);
  return checked;
}

/// Same for an input matrix x (numeric derivative of loss() w.r.t. each entry of x).
inline void expectInputGradsMatch(Mat& x, const Mat& analytic, const std::function<double()>& loss,
                                  float eps = 1e-3f, double abs_tol = 2e-3, double rel_tol = 2e-2) {
  ASSERT_EQ(x.rows(), analytic.rows());
  ASSERT_EQ(x.cols(), analytic.cols());
  int bad = 0;
  for (int i = 0; i < x.size(); ++i) {
    const float orig = x.data()[i];
    const double l0 = loss();
    x.data()[i] = orig + eps;
    const double lp = loss();
    x.data()[i] = orig - eps;
    const double lm = loss();
    x.data()[i] = orig;
    if (crossesKink(lp, l0, lm, eps)) continue;
    const double numeric = (lp - lm) / (2.0 * static_cast<double>(eps));
    const double err = std::fabs(numeric - static_cast<double>(analytic.data()[i]));
    if (err > abs_tol + rel_tol * std::fabs(numeric)) {
      ++bad;
      ADD_FAILURE() << "input " << i << ": analytic " << analytic.data()[i] << " numeric "
                    << numeric;
      if (bad > 5) return;
    }
  }
}

}  // namespace trainer::test
