#include <trainer/run_phases.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

namespace trainer {

void to_json(nlohmann::json& j, const RunRecord& r) {
  j = {{"algo_flag", r.algo_flag}, {"seed", r.seed},      {"total_steps", r.total_steps},
       {"attention", r.attention}, {"td3", r.td3},        {"obs_noise", r.obs_noise},
       {"randomise", r.randomise}, {"groups", r.groups},  {"uavs", r.uavs},
       {"uavs_min", r.uavs_min},   {"command", r.command}};
}

void from_json(const nlohmann::json& j, RunRecord& r) {
  const RunRecord d;
  r.algo_flag = j.at("algo_flag").get<std::string>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.total_steps = j.at("total_steps").get<long long>();
  r.attention = j.value("attention", d.attention);
  r.td3 = j.value("td3", d.td3);
  r.obs_noise = j.value("obs_noise", d.obs_noise);
  r.randomise = j.value("randomise", d.randomise);
  r.groups = j.value("groups", d.groups);
  r.uavs = j.value("uavs", d.uavs);
  r.uavs_min = j.value("uavs_min", d.uavs_min);
  r.command = j.value("command", d.command);
}

RunRecord runRecordOf(const RunOptions& opt, long long total_steps) {
  RunRecord r;
  r.algo_flag = algoFlag(opt.algo);
  r.seed = opt.seed;
  r.total_steps = total_steps;
  r.attention = opt.attention;
  r.td3 = opt.td3;
  r.obs_noise = opt.obs_noise;
  r.randomise = opt.randomise;
  r.groups = opt.groups;
  r.uavs = opt.uavs;
  r.uavs_min = opt.uavs_min;
  r.command = opt.command_line;
  return r;
}

RunOptions resumeOptions(const RunRecord& r, const RunOptions& cli, const std::string& dir) {
  RunOptions opt = cli;
  opt.out_dir = dir;
  opt.config_path = (std::filesystem::path(dir) / "config.yaml").string();
  opt.algo = parseAlgo(r.algo_flag);
  opt.seed = r.seed;
  if (cli.steps == 0) opt.steps = r.total_steps;
  opt.attention = r.attention;
  opt.td3 = r.td3;
  opt.obs_noise = r.obs_noise;
  opt.randomise = r.randomise;
  opt.groups = r.groups;
  opt.uavs = r.uavs;
  opt.uavs_min = r.uavs_min;
  return opt;
}

void applyOverrides(const RunOptions& opt, TrainConfig& cfg) {
  if (!opt.attention.empty()) cfg.net.attention = opt.attention;
  if (opt.td3 == 0) {
    cfg.algo.twin_critics = false;
    cfg.algo.target_noise = 0.0f;
    cfg.algo.policy_delay = 1;
  } else if (opt.td3 == 1) {
    cfg.algo.twin_critics = true;
    if (cfg.algo.target_noise <= 0.0f) cfg.algo.target_noise = 0.2f;
    if (cfg.algo.policy_delay < 2) cfg.algo.policy_delay = 2;
  }
  if (opt.obs_noise >= 0.0f) {
    cfg.env.obs_noise_pos_m = 0.001f * opt.obs_noise;
    cfg.env.obs_noise_rot = 0.001f * opt.obs_noise;
    cfg.env.obs_noise_vel_m_s = 0.002f * opt.obs_noise;
    cfg.env.obs_noise_omega_rad_s = 0.002f * opt.obs_noise;
  }
  if (opt.randomise >= 0.0f) {
    cfg.env.mass_rand_frac = opt.randomise;
    cfg.env.motor_tau_rand_frac = opt.randomise;
  }
  if (opt.groups > 0) cfg.env.groups = opt.groups;
  if (opt.uavs > 0) cfg.env.uavs = opt.uavs;
  if (opt.uavs_min >= 0) cfg.env.uavs_min = opt.uavs_min;
  if (cfg.env.uavs_min > cfg.env.uavs) {
    throw std::runtime_error("--uavs-min " + std::to_string(cfg.env.uavs_min) +
                             " exceeds the swarm size " + std::to_string(cfg.env.uavs));
  }
  if (opt.steps > 0) cfg.algo.total_steps = opt.steps;
}

void to_json(nlohmann::json& j, const EvalResult& e) {
  j = {{"swarm_error_m", e.swarm_error_m},
       {"slot_error_m", e.slot_error_m},
       {"crash_rate", e.crash_rate},
       {"settle_s", e.settle_s},
       {"settled", e.settled},
       {"held", e.held},
       {"passes", e.passes()},
       {"episodes", e.episodes}};
}

double evalScore(const EvalResult& e, int agents) {
  const double metric = agents > 1 ? e.swarm_error_m + 0.2 * e.slot_error_m : e.slot_error_m;
  return e.crash_rate * 10.0 + metric;
}

bool finalEvalExported(const EvalResult& e, bool stop_on_pass) {
  return e.episodes > 0 && e.crash_rate == 0.0 && e.settled == e.episodes &&
         (!stop_on_pass || e.passes());
}

int UpdateSchedule::due(long long env_steps_after, std::size_t replay_rows, double& credit) const {
  if (env_steps_after < a_.warmup_critic_steps ||
      replay_rows * static_cast<std::size_t>(agents_) < static_cast<std::size_t>(a_.batch)) {
    return 0;
  }
  credit += static_cast<double>(a_.updates_per_step) * groups_;
  int n = 0;
  while (credit >= 1.0) {
    credit -= 1.0;
    ++n;
  }
  return n;
}

WeightChange weightChangeBetween(const CurriculumConfig& k, const RewardConfig& r, long long before,
                                 long long after, long long total) {
  WeightChange w;
  w.curriculum = k.every_steps > 0 && after / k.every_steps != before / k.every_steps;
  const bool anneal_coll = r.w_coll_anneal_frac > 0.0f && r.w_coll > 0.0f;
  w.anneal = anneal_coll && collAnnealStage(r, after, total) != collAnnealStage(r, before, total);
  return w;
}

bool hasScheduledWeights(const CurriculumConfig& k, const RewardConfig& r) {
  return k.every_steps > 0 || (r.w_coll_anneal_frac > 0.0f && r.w_coll > 0.0f);
}

int ChunkPlan::totalUpdates() const {
  int n = 0;
  for (int u : updates) n += u;
  return n;
}

int chunkIterations(long long chunk_steps, int groups) {
  if (chunk_steps <= 0 || groups <= 0)
    throw std::invalid_argument("chunkIterations: chunk_steps and groups must be > 0");
  return static_cast<int>((chunk_steps + groups - 1) / groups);
}

ChunkPlan planChunk(const UpdateSchedule& s, int iterations, int groups, long long env_steps,
                    long long total, std::size_t replay_rows, double& credit) {
  ChunkPlan p;
  for (int i = 0; i < iterations; ++i) {
    const long long before = env_steps + static_cast<long long>(i) * groups;
    if (before >= total) break;
    const long long after = before + groups;
    p.updates.push_back(s.due(after, replay_rows, credit));
    p.actor_on.push_back(s.actorOn(after) ? 1 : 0);
    ++p.iterations;
  }
  return p;
}

}  // namespace trainer
