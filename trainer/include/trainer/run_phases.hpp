#pragma once
// The pure-logic parts of a swarm_train run (no Simbody; unit-tested in
// tests/unit/trainer/test_run_phases.cpp): the run's options and their one JSON mapping
// (run.json), CLI overrides of the config, the update schedule (update-to-data credit),
// the scheduled reward-weight changes, the chunked-lag plan that lets collection and
// learning overlap on two threads, and the choice of the evaluated policy to export.
// train_loop.cpp strings these phases together around the environment and the learner.
#include <trainer/config.hpp>

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace trainer {

struct RunOptions {
  std::string config_path;
  std::string out_dir;
  std::string resume_dir;  // non-empty: continue the run stored there
  Algo algo = Algo::kPerMaddpgGat;
  std::uint64_t seed = 1;
  long long steps = 0;  // 0: config's algo.total_steps
  std::string command_line;
  // Beyond-paper switches (override the config when set).
  std::string attention;    // "", distance, kinematic
  int td3 = -1;             // -1 keep config, 0 plain DDPG critic, 1 twin + smoothing + delay
  float obs_noise = -1.0f;  // multiplier of L2F's noise levels (-1 keep config)
  float randomise = -1.0f;  // mass and motor-lag randomisation fraction (-1 keep config)
  int groups = 0;           // 0 keep config
  int uavs = 0;             // 0 keep config: agents per group (the critic's size)
  int uavs_min = -1;        // -1 keep config: varying N, each episode flies U{uavs_min..uavs}
  bool quiet = false;
};

/// run.json: what --resume needs to rebuild the run's options (the config itself is the
/// copy in config.yaml). One mapping both ways (to_json / from_json); keys other than
/// algo_flag, seed and total_steps may be missing (older run.json) and keep their defaults.
struct RunRecord {
  std::string algo_flag;
  std::uint64_t seed = 1;
  long long total_steps = 0;
  std::string attention;
  int td3 = -1;
  float obs_noise = -1.0f;
  float randomise = -1.0f;
  int groups = 0;
  int uavs = 0;
  int uavs_min = -1;
  std::string command;
};
void to_json(nlohmann::json& j, const RunRecord& r);
void from_json(const nlohmann::json& j, RunRecord& r);

/// The record of a run started with opt whose config (after overrides) runs total_steps.
RunRecord runRecordOf(const RunOptions& opt, long long total_steps);
/// The options that continue the recorded run in dir (steps: the record's total unless
/// cli.steps > 0; quiet and command_line from cli).
RunOptions resumeOptions(const RunRecord& r, const RunOptions& cli, const std::string& dir);

/// Applies the CLI switches of opt to cfg (throws on --uavs-min above the swarm size).
void applyOverrides(const RunOptions& opt, TrainConfig& cfg);

struct EvalResult {
  double swarm_error_m = 0.0;  // mean over episodes of E (last 100 steps)
  double slot_error_m = 0.0;
  double crash_rate = 0.0;
  double settle_s = -1.0;  // mean settle time of the episodes that settled
  int settled = 0;         // episodes with E (N>1) / slot error (N=1) < 0.05 m at the end, no crash
  int held = 0;            // episodes without crash whose metric stayed < 0.05 m over the last 1 s
  int episodes = 0;
  std::array<double, 3>
      abs_err_tail_m{};        // agent 0: mean over episodes of |mean signed error| per axis
  double yaw_rate_tail = 0.0;  // agent 0: mean |omega_z| over the last 100 steps
  /// The from-scratch pass criterion: every episode held, none crashed.
  bool passes() const { return episodes > 0 && crash_rate == 0.0 && held == episodes; }
};
/// The manifest's eval_best / eval_final block.
void to_json(nlohmann::json& j, const EvalResult& e);

/// Score for picking the exported policy: crashes dominate, then the formation metric.
double evalScore(const EvalResult& e, int agents);
/// Whether the final evaluation is exported instead of the best one: no crash, every
/// episode settled, and (with algo.stop_on_pass) the pass criterion.
bool finalEvalExported(const EvalResult& final_eval, bool stop_on_pass);

/// Update-to-data credit: after each collection iteration (groups env steps) it adds
/// updates_per_step x groups once the critic warm-up is over and the replay holds a batch,
/// and hands out the whole updates. Deterministic: a function of the step count and the
/// replay rows the learner sees.
class UpdateSchedule {
 public:
  UpdateSchedule(const AlgoConfig& a, int groups, int agents)
      : a_(a), groups_(groups), agents_(agents) {}
  /// Updates due after the iteration that brought the run to env_steps_after, with
  /// replay_rows rows visible to the learner; credit is the carried fraction (checkpointed).
  int due(long long env_steps_after, std::size_t replay_rows, double& credit) const;
  /// Whether those updates may move the actor (the actor warm-up is over).
  bool actorOn(long long env_steps_after) const { return env_steps_after >= a_.warmup_actor_steps; }

 private:
  AlgoConfig a_;
  int groups_, agents_;
};

/// Scheduled reward weights: which changes fall between two step counts (curriculum
/// stage, annealed w_coll stage). Any of them means new weights and a relabelled replay.
struct WeightChange {
  bool curriculum = false;
  bool anneal = false;
  bool any() const { return curriculum || anneal; }
};
WeightChange weightChangeBetween(const CurriculumConfig& k, const RewardConfig& r,
                                 long long steps_before, long long steps_after,
                                 long long total_steps);
/// Whether the run has scheduled weights at all (then the replay stores reward terms).
bool hasScheduledWeights(const CurriculumConfig& k, const RewardConfig& r);

/// Chunked lag (algo.chunk_steps > 0): the run advances in chunks of `iterations`
/// collection iterations. While chunk c is collected with the actor as it was after the
/// updates of chunk c - 1, the learner runs the updates scheduled for chunk c on the replay
/// as it was at the end of chunk c - 1; the chunk's rows join the replay at its end. The
/// plan is fixed before the chunk starts, so one thread (collect, then learn) and two
/// threads (both at once) compute the same thing.
struct ChunkPlan {
  int iterations = 0;        // collection iterations in this chunk (the last may be shorter)
  std::vector<int> updates;  // per iteration: learner updates due
  std::vector<std::uint8_t> actor_on;  // per iteration: whether they may move the actor
  int totalUpdates() const;
};
/// Collection iterations per chunk for chunk_steps env steps and groups sim groups.
int chunkIterations(long long chunk_steps, int groups);
/// The plan of the chunk that starts at env_steps (credit carried in and out).
ChunkPlan planChunk(const UpdateSchedule& s, int iterations, int groups, long long env_steps,
                    long long total_steps, std::size_t replay_rows, double& credit);

}  // namespace trainer
