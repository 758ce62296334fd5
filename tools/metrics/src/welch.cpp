#include "metrics/welch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>

namespace metrics {

namespace {

void meanVar(const std::vector<double>& x, double& mean, double& var) {
  double sum = 0.0;
  for (double v : x) {
    if (!std::isfinite(v)) throw std::invalid_argument("welchTTest: non-finite sample value");
    sum += v;
  }
  mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  var = ss / static_cast<double>(x.size() - 1);
}

}  // namespace

WelchResult welchTTest(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) {
    throw std::invalid_argument("welchTTest: each sample needs at least 2 values");
  }
  WelchResult r;
  meanVar(a, r.mean_a, r.var_a);
  meanVar(b, r.mean_b, r.var_b);
  const double na = static_cast<double>(a.size());
  const double nb = static_cast<double>(b.size());
  const double sa = r.var_a / na;
  const double sb = r.var_b / nb;
  if (!(sa + sb > 0.0)) {
    throw std::invalid_argument("welchTTest: both samples have zero variance");
  }
  r.t = (r.mean_a - r.mean_b) / std::sqrt(sa + sb);
  r.dof = (sa + sb) * (sa + sb) / (sa * sa / (na - 1.0) + sb * sb / (nb - 1.0));
  const boost::math::students_t dist(r.dof);
  r.p_two_sided = 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(r.t)));
  return r;
}

double tailMean(const std::vector<double>& y, double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("tailMean: fraction must be in (0, 1]");
  const std::size_t n = y.size();
  const std::size_t count = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(n))));
  double sum = 0.0;
  int used = 0;
  for (std::size_t i = n > count ? n - count : 0; i < n; ++i) {
    if (std::isfinite(y[i])) {
      sum += y[i];
      ++used;
    }
  }
  return used > 0 ? sum / used : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace metrics
