#include "eval/stats.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace eval {

namespace {

std::uint64_t parseSeed(const std::string& whole, const std::string& part) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--seeds '" + whole + "': " + why +
                                 " (want A-B with 0 <= A <= B, or one seed A)");
  };
  if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos) {
    throw bad("'" + part + "' is not a non-negative integer");
  }
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(part.c_str(), &end, 10);
  if (errno == ERANGE || v > kMaxSeed)
    throw bad(fmt::format("seed {} is above {}", part, kMaxSeed));
  return v;
}

// The finite values of a field that is present (not null).
template <class Get>
std::vector<double> present(const std::vector<RunRow>& rows, Get get) {
  std::vector<double> out;
  for (const auto& r : rows) {
    const std::optional<double> v = get(r);
    if (v && std::isfinite(*v)) out.push_back(*v);
  }
  return out;
}

nlohmann::json orNull(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string cell(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? fmt::format("{:.9g}", *v) : std::string();
}
std::string cell(const std::optional<int>& v) {
  return v ? std::to_string(*v) : std::string();
}

}  // namespace

SeedRange parseSeedRange(const std::string& text) {
  SeedRange r;
  const auto dash = text.find('-');
  if (dash == std::string::npos) {
    r.first = r.last = parseSeed(text, text);
  } else {
    r.first = parseSeed(text, text.substr(0, dash));
    r.last = parseSeed(text, text.substr(dash + 1));
    if (r.last < r.first) {
      throw std::invalid_argument(fmt::format(
          "--seeds '{}': the last seed {} is below the first {}", text, r.last, r.first));
    }
  }
  if (r.last - r.first >= kMaxSeedCount) {
    throw std::invalid_argument(
        fmt::format("--seeds '{}': more than {} seeds in one batch", text, kMaxSeedCount));
  }
  return r;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty() || !(p >= 0.0 && p <= 100.0)) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string runsCsvHeader() {
  return "seed,uavs,uavs_final,steps,collisions,crashes,min_separation_m,swarm_error_final,"
         "swarm_error_mean,slot_error_final,settle_step,recovery_steps,goal_error_final,"
         "fallback_steps,epochs,tracking_error_max_m,wall_s";
}

std::string runsCsvLine(const RunRow& r) {
  const metrics::RunMetrics& m = r.metrics;
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.4f},{:.3f}", r.seed,
                     m.uavs_initial, m.uavs_final, m.steps, m.collisions, m.crashes,
                     cell(m.min_separation_m), cell(m.swarm_error_final), cell(m.swarm_error_mean),
                     cell(m.slot_error_final), cell(m.settle_step), cell(m.recovery_steps),
                     cell(m.goal_error_final), r.fallback_steps, r.epochs, r.tracking_error_max_m,
                     r.wall_s);
}

nlohmann::json summaryJson(const std::vector<RunRow>& rows, const BatchInfo& info) {
  nlohmann::json j;
  j["scenario"] = info.scenario;
  j["controller"] = info.controller;
  j["weights"] = info.weights ? nlohmann::json(*info.weights) : nlohmann::json(nullptr);
  j["uavs"] = info.uavs;
  j["radius_m"] = info.radius_m;
  j["steps"] = info.steps;
  j["seeds"] = fmt::format("{}-{}", info.seeds.first, info.seeds.last);
  j["safety_filter"] = info.safety_filter;
  j["transit"] = info.transit;
  if (info.transit) {
    j["transit_profile"] = flight::transitProfileName(info.transit_params.profile);
    j["transit_speed_m_s"] = info.transit_params.max_speed_m_s;
    j["transit_accel_m_s2"] = info.transit_params.max_accel_m_s2;
    j["transit_jerk_m_s3"] = info.transit_params.max_jerk_m_s3;
    j["transit_entry_decel_m_s2"] = info.transit_params.entry_decel_m_s2;
  }

  int with_collision = 0, collisions = 0, crashes = 0;
  std::vector<std::uint64_t> seeds_collision, seeds_crash;
  double min_sep = std::numeric_limits<double>::infinity();
  double wall = 0.0;
  for (const auto& r : rows) {
    collisions += r.metrics.collisions;
    crashes += r.metrics.crashes;
    if (r.metrics.collisions > 0) {
      ++with_collision;
      seeds_collision.push_back(r.seed);
    }
    if (r.metrics.crashes > 0) seeds_crash.push_back(r.seed);
    if (r.metrics.min_separation_m) min_sep = std::min(min_sep, *r.metrics.min_separation_m);
    wall += r.wall_s;
  }
  const auto min_seps = present(rows, [](const RunRow& r) { return r.metrics.min_separation_m; });
  const auto e_final = present(rows, [](const RunRow& r) { return r.metrics.swarm_error_final; });
  const auto slot_final = present(rows, [](const RunRow& r) { return r.metrics.slot_error_final; });
  const auto settle = present(rows, [](const RunRow& r) -> std::optional<double> {
    if (r.metrics.settle_step) return *r.metrics.settle_step;
    return std::nullopt;
  });
  const auto recovery = present(rows, [](const RunRow& r) -> std::optional<double> {
    if (r.metrics.recovery_steps) return *r.metrics.recovery_steps;
    return std::nullopt;
  });
  std::vector<double> tracking;
  std::uint64_t fallback = 0, uav_steps = 0;
  for (const auto& r : rows) {
    tracking.push_back(r.tracking_error_max_m);
    fallback += r.fallback_steps;
    uav_steps += r.uav_steps;
  }
  // The share of UAV-steps the PID flew for the actor (the safety handover, fallbacks).
  j["handover_fraction"] =
      uav_steps == 0
          ? nlohmann::json(nullptr)
          : nlohmann::json(static_cast<double>(fallback) / static_cast<double>(uav_steps));
  j["runs"] = rows.size();
  j["runs_with_collision"] = with_collision;
  j["collisions_total"] = collisions;
  j["crashes_total"] = crashes;
  j["runs_with_crash"] = seeds_crash.size();
  j["min_separation_m"] = orNull(min_sep);
  j["min_separation_p05_m"] = orNull(percentile(min_seps, 5.0));
  j["swarm_error_final_mean"] = orNull(mean(e_final));
  j["swarm_error_final_p95"] = orNull(percentile(e_final, 95.0));
  j["slot_error_final_mean"] = orNull(mean(slot_final));
  j["slot_error_final_p95"] = orNull(percentile(slot_final, 95.0));
  j["runs_settled"] = settle.size();
  j["settle_step_mean"] = orNull(mean(settle));
  j["settle_step_p95"] = orNull(percentile(settle, 95.0));
  j["runs_recovered"] = recovery.size();
  j["recovery_steps_mean"] = orNull(mean(recovery));
  j["recovery_steps_p95"] = orNull(percentile(recovery, 95.0));
  j["tracking_error_max_m"] =
      tracking.empty() ? nlohmann::json(nullptr)
                       : nlohmann::json(*std::max_element(tracking.begin(), tracking.end()));
  j["tracking_error_max_p95_m"] = orNull(percentile(tracking, 95.0));
  j["seeds_with_collision"] = seeds_collision;
  j["seeds_with_crash"] = seeds_crash;
  j["wall_s"] = wall;
  j["s_per_seed"] = rows.empty() ? nlohmann::json(nullptr) : nlohmann::json(wall / rows.size());
  return j;
}

}  // namespace eval
