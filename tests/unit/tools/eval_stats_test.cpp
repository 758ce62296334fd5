// swarm_eval's bookkeeping (tools/eval/include/eval/stats.hpp): seed ranges, percentiles,
// runs.csv lines and summary.json, on synthetic rows with known answers (no Simbody, no DDS).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "eval/stats.hpp"
#include "sim/csv_table.hpp"

namespace {

eval::RunRow row(std::uint64_t seed, int collisions, int crashes, double min_sep, double e_final,
                 std::optional<int> settle, std::optional<int> recovery = std::nullopt) {
  eval::RunRow r;
  r.seed = seed;
  r.metrics.uavs_initial = 5;
  r.metrics.uavs_final = 5 - crashes;
  r.metrics.steps = 500;
  r.metrics.collisions = collisions;
  r.metrics.crashes = crashes;
  r.metrics.min_separation_m = min_sep;
  r.metrics.swarm_error_final = e_final;
  r.metrics.settle_step = settle;
  r.metrics.recovery_steps = recovery;
  r.wall_s = 0.5;
  return r;
}

TEST(EvalSeedRange, ParsesARangeAndASingleSeed) {
  const eval::SeedRange r = eval::parseSeedRange("3-102");
  EXPECT_EQ(r.first, 3u);
  EXPECT_EQ(r.last, 102u);
  EXPECT_EQ(r.count(), 100u);
  const eval::SeedRange one = eval::parseSeedRange("11");
  EXPECT_EQ(one.first, 11u);
  EXPECT_EQ(one.count(), 1u);
  EXPECT_EQ(eval::parseSeedRange("0-0").count(), 1u);
}

TEST(EvalSeedRange, RejectsBadRangesWithOneLine) {
  for (const std::string bad : {"5-2", "", "-", "-5", "1-", "a-b", "1-2-3", "1.5", " 1-2",
                                "1-99999999999999999999", "0-9223372036854775808", "0-1000000"}) {
    try {
      eval::parseSeedRange(bad);
      ADD_FAILURE() << "'" << bad << "' accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_NE(what.find("--seeds"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(eval::parseSeedRange("0-999999").count(), eval::kMaxSeedCount);
}

TEST(EvalPercentile, InterpolatesBetweenClosestRanks) {
  // numpy.percentile([4, 1, 3, 2], 95) = 3.85; median of an even count = mean of the middle.
  EXPECT_DOUBLE_EQ(eval::percentile({4, 1, 3, 2}, 95.0), 3.85);
  EXPECT_DOUBLE_EQ(eval::percentile({4, 1, 3, 2}, 50.0), 2.5);
  EXPECT_DOUBLE_EQ(eval::percentile({7}, 95.0), 7.0);
  EXPECT_DOUBLE_EQ(eval::percentile({1, 2, 3}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(eval::percentile({1, 2, 3}, 100.0), 3.0);
  EXPECT_TRUE(std::isnan(eval::percentile({}, 95.0)));
}

TEST(EvalSummary, CountsCollisionsAndAveragesOnlyWhatIsPresent) {
  std::vector<eval::RunRow> rows = {
      row(10, 0, 0, 0.31, 0.010, 200),
      row(11, 1, 2, 0.08, 0.020, 300),           // a collision: two UAVs lost
      row(12, 2, 2, 0.05, 0.030, std::nullopt),  // never settled
      row(13, 0, 1, 0.29, 0.040, 250),           // a crash without a collision
  };
  const double tracking[] = {0.01, 0.03, 0.0, 0.02};
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].tracking_error_max_m = tracking[i];
  eval::BatchInfo info;
  info.scenario = "formation";
  info.controller = "pid";
  info.uavs = 5;
  info.seeds = {10, 13};
  const auto j = eval::summaryJson(rows, info);
  for (const char* key :
       {"runs", "runs_with_collision", "collisions_total", "crashes_total", "min_separation_m",
        "swarm_error_final_mean", "swarm_error_final_p95", "settle_step_mean", "settle_step_p95"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["runs"], 4);
  EXPECT_EQ(j["runs_with_collision"], 2);
  EXPECT_EQ(j["collisions_total"], 3);
  EXPECT_EQ(j["crashes_total"], 5);
  EXPECT_EQ(j["runs_with_crash"], 3);
  EXPECT_EQ(j["seeds_with_collision"], (std::vector<std::uint64_t>{11, 12}));
  EXPECT_EQ(j["seeds_with_crash"], (std::vector<std::uint64_t>{11, 12, 13}));
  EXPECT_DOUBLE_EQ(j["min_separation_m"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["min_separation_p05_m"].get<double>(),
                   eval::percentile({0.31, 0.08, 0.05, 0.29}, 5));
  EXPECT_GT(j["min_separation_p05_m"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["swarm_error_final_mean"].get<double>(), 0.025);
  EXPECT_DOUBLE_EQ(j["swarm_error_final_p95"].get<double>(),
                   eval::percentile({0.01, 0.02, 0.03, 0.04}, 95));
  EXPECT_EQ(j["runs_settled"], 3);
  EXPECT_DOUBLE_EQ(j["settle_step_mean"].get<double>(), 250.0);  // seed 12 left out
  EXPECT_DOUBLE_EQ(j["settle_step_p95"].get<double>(), 295.0);
  EXPECT_TRUE(j["recovery_steps_mean"].is_null());
  EXPECT_EQ(j["seeds"], "10-13");
  EXPECT_DOUBLE_EQ(j["s_per_seed"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["tracking_error_max_m"].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(j["tracking_error_max_p95_m"].get<double>(),
                   eval::percentile({0.01, 0.03, 0.0, 0.02}, 95));
}

TEST(EvalSummary, NoRunsGiveNullsNotZeros) {
  const auto j = eval::summaryJson({}, eval::BatchInfo{});
  EXPECT_EQ(j["runs"], 0);
  EXPECT_TRUE(j["min_separation_m"].is_null());
  EXPECT_TRUE(j["swarm_error_final_mean"].is_null());
  EXPECT_TRUE(j["settle_step_p95"].is_null());
}

TEST(EvalRunsCsv, OneCellPerHeaderColumnAndEmptyForNull) {
  const std::string header = eval::runsCsvHeader();
  const auto cols = sim::splitCsvLine(header);
  const auto cells =
      sim::splitCsvLine(eval::runsCsvLine(row(7, 1, 2, 0.08, 0.02, std::nullopt, 42)));
  ASSERT_EQ(cells.size(), cols.size());
  auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return cells[i];
    ADD_FAILURE() << "no column " << name;
    return std::string();
  };
  EXPECT_EQ(at("seed"), "7");
  EXPECT_EQ(at("collisions"), "1");
  EXPECT_EQ(at("crashes"), "2");
  EXPECT_EQ(at("uavs"), "5");
  EXPECT_EQ(at("settle_step"), "");
  EXPECT_EQ(at("recovery_steps"), "42");
  EXPECT_EQ(at("tracking_error_max_m"), "0.0000");
  EXPECT_DOUBLE_EQ(std::stod(at("min_separation_m")), 0.08);
  EXPECT_DOUBLE_EQ(std::stod(at("swarm_error_final")), 0.02);
}

}  // namespace
