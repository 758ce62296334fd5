#include <trainer/train_loop.hpp>

#include <trainer/actor_init.hpp>
#include <trainer/export.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace trainer {
namespace fs = std::filesystem;
namespace {

constexpr std::uint64_t kEvalSeed = 900001;  // same start states for every evaluation
constexpr std::uint32_t kCheckpointMagic = 0x54504b43;  // "CKPT"
constexpr std::uint32_t kCheckpointVersion = 6;  // 3: replay rows carry the present-agent mask; 4: first pass, reward terms; 5: 8 reward terms (c(d_nn) apart); 6: the actor's moving average

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string gitCommit() {
  std::string out;
  if (FILE* p = popen("git rev-parse HEAD 2>/dev/null", "r")) {
    char buf[128];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  if (out.empty()) return "unknown";
  // Uncommitted changes to tracked files: the commit alone does not reproduce this run.
  if (std::system("git diff --quiet HEAD -- 2>/dev/null") != 0) out += "-dirty";
  return out;
}

nlohmann::json evalJson(const EvalResult& e) {
  return {{"swarm_error_m", e.swarm_error_m}, {"slot_error_m", e.slot_error_m},
          {"crash_rate", e.crash_rate},       {"settle_s", e.settle_s},
          {"settled", e.settled},             {"held", e.held},
          {"passes", e.passes()},             {"episodes", e.episodes}};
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
    throw std::runtime_error("--uavs-min " + std::to_string(cfg.env.uavs_min) + " exceeds the swarm size " + std::to_string(cfg.env.uavs));
  }
  if (opt.steps > 0) cfg.algo.total_steps = opt.steps;
}

struct RunState {
  long long env_steps = 0;
  long long episodes = 0;
  double wall_s = 0.0;
  double update_credit = 0.0;
  double best_score = 1e9;
  long long best_step = -1;
  EvalResult best_eval;
  EvalResult last_eval;
  FloatBuffer best_actor;
  FloatBuffer last_eval_actor;     // eval_policy target: the parameters the last evaluation flew (not checkpointed)
  long long first_pass_step = -1;  // first evaluation that passes (EvalResult::passes)
  double first_pass_wall_s = -1.0;
};

void saveCheckpoint(const std::string& path, const RunState& rs, const Learner& learner, const ReplayBuffer& rb,
                    const Rng& rng) {
  std::ostringstream os(std::ios::binary);
  os.write(reinterpret_cast<const char*>(&kCheckpointMagic), 4);
  os.write(reinterpret_cast<const char*>(&kCheckpointVersion), 4);
  os.write(reinterpret_cast<const char*>(&rs.env_steps), sizeof rs.env_steps);
  os.write(reinterpret_cast<const char*>(&rs.episodes), sizeof rs.episodes);
  os.write(reinterpret_cast<const char*>(&rs.wall_s), sizeof rs.wall_s);
  os.write(reinterpret_cast<const char*>(&rs.update_credit), sizeof rs.update_credit);
  os.write(reinterpret_cast<const char*>(&rs.best_score), sizeof rs.best_score);
  os.write(reinterpret_cast<const char*>(&rs.best_step), sizeof rs.best_step);
  os.write(reinterpret_cast<const char*>(&rs.best_eval), sizeof rs.best_eval);  // plain struct
  os.write(reinterpret_cast<const char*>(&rs.last_eval), sizeof rs.last_eval);
  os.write(reinterpret_cast<const char*>(&rs.first_pass_step), sizeof rs.first_pass_step);
  os.write(reinterpret_cast<const char*>(&rs.first_pass_wall_s), sizeof rs.first_pass_wall_s);
  const std::uint64_t nb = rs.best_actor.size();
  os.write(reinterpret_cast<const char*>(&nb), sizeof nb);
  os.write(reinterpret_cast<const char*>(rs.best_actor.data()), static_cast<std::streamsize>(nb * sizeof(float)));
  std::ostringstream rng_text;
  rng_text << rng;
  const std::string rt = rng_text.str();
  const std::uint64_t rl = rt.size();
  os.write(reinterpret_cast<const char*>(&rl), sizeof rl);
  os.write(rt.data(), static_cast<std::streamsize>(rl));
  learner.save(os);
  rb.save(os);
  writeFileAtomic(path, os.str());
}

void loadCheckpoint(const std::string& path, RunState& rs, Learner& learner, ReplayBuffer& rb, Rng& rng) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::runtime_error(path + ": cannot open checkpoint");
  std::uint32_t magic = 0, version = 0;
  is.read(reinterpret_cast<char*>(&magic), 4);
  is.read(reinterpret_cast<char*>(&version), 4);
  if (magic != kCheckpointMagic) throw std::runtime_error(path + ": not a checkpoint");
  if (version != kCheckpointVersion) {
    throw std::runtime_error(path + ": checkpoint format " + std::to_string(version) + ", this swarm_train reads format " +
                             std::to_string(kCheckpointVersion) + " (resume with the trainer that wrote it)");
  }
  is.read(reinterpret_cast<char*>(&rs.env_steps), sizeof rs.env_steps);
  is.read(reinterpret_cast<char*>(&rs.episodes), sizeof rs.episodes);
  is.read(reinterpret_cast<char*>(&rs.wall_s), sizeof rs.wall_s);
  is.read(reinterpret_cast<char*>(&rs.update_credit), sizeof rs.update_credit);
  is.read(reinterpret_cast<char*>(&rs.best_score), sizeof rs.best_score);
  is.read(reinterpret_cast<char*>(&rs.best_step), sizeof rs.best_step);
  is.read(reinterpret_cast<char*>(&rs.best_eval), sizeof rs.best_eval);
  is.read(reinterpret_cast<char*>(&rs.last_eval), sizeof rs.last_eval);
  is.read(reinterpret_cast<char*>(&rs.first_pass_step), sizeof rs.first_pass_step);
  is.read(reinterpret_cast<char*>(&rs.first_pass_wall_s), sizeof rs.first_pass_wall_s);
  std::uint64_t nb = 0;
  is.read(reinterpret_cast<char*>(&nb), sizeof nb);
  rs.best_actor.resize(nb);
  is.read(reinterpret_cast<char*>(rs.best_actor.data()), static_cast<std::streamsize>(nb * sizeof(float)));
  std::uint64_t rl = 0;
  is.read(reinterpret_cast<char*>(&rl), sizeof rl);
  std::string rt(rl, '\0');
  is.read(rt.data(), static_cast<std::streamsize>(rl));
  std::istringstream(rt) >> rng;
  learner.load(is);
  rb.load(is);
}

// Score for picking the exported policy: crashes dominate, then the formation metric.
double evalScore(const EvalResult& e, int n) {
  const double metric = n > 1 ? e.swarm_error_m + 0.2 * e.slot_error_m : e.slot_error_m;
  return e.crash_rate * 10.0 + metric;
}

}  // namespace

EvalResult evaluate(Learner& learner, SwarmEnv& env, std::uint64_t seed) {
  const int G = env.groups(), N = env.agents(), D = env.obsDim();
  env.resetAllWithSeeds(seed);
  Mat obs(D, G * N);
  std::vector<float> actions(static_cast<std::size_t>(G * N * 4));
  std::vector<char> recorded(static_cast<std::size_t>(G), 0);
  EvalResult r;
  double settle_sum = 0.0;
  int settle_n = 0;
  for (int t = 0; t < env.config().episode_steps; ++t) {
    for (int g = 0; g < G; ++g) obs.middleCols(g * N, N) = Eigen::Map<const Mat>(env.obs(g), D, N);
    const Mat& u = learner.act(obs);
    for (int c = 0; c < G * N; ++c)
      for (int k = 0; k < 4; ++k) actions[static_cast<std::size_t>(c * 4 + k)] = u(k, c);
    env.step(actions.data());
    for (int g = 0; g < G; ++g) {
      if (env.done(g) && !recorded[static_cast<std::size_t>(g)]) {
        recorded[static_cast<std::size_t>(g)] = 1;
        const EpisodeStats& ep = env.lastEpisode(g);
        r.swarm_error_m += ep.swarm_error_m;
        r.slot_error_m += ep.slot_error_m;
        r.crash_rate += ep.crashed ? 1.0 : 0.0;
        const double metric = ep.uavs > 1 ? ep.swarm_error_m : ep.slot_error_m;
        if (!ep.crashed && metric < 0.05) ++r.settled;
        if (ep.held) ++r.held;
        for (int k = 0; k < 3; ++k) r.abs_err_tail_m[static_cast<std::size_t>(k)] += std::fabs(ep.err_tail_m[static_cast<std::size_t>(k)]);
        r.yaw_rate_tail += ep.yaw_rate_tail;
        if (ep.settle_step >= 0) {
          settle_sum += ep.settle_step * 0.01;
          ++settle_n;
        }
        ++r.episodes;
      }
    }
  }
  if (r.episodes > 0) {
    r.swarm_error_m /= r.episodes;
    r.slot_error_m /= r.episodes;
    r.crash_rate /= r.episodes;
    for (double& x : r.abs_err_tail_m) x /= r.episodes;
    r.yaw_rate_tail /= r.episodes;
  }
  r.settle_s = settle_n > 0 ? settle_sum / settle_n : -1.0;
  return r;
}

int runTraining(const RunOptions& opt_in) {
  RunOptions opt = opt_in;
  const bool resuming = !opt.resume_dir.empty();
  if (resuming) {
    opt.out_dir = opt.resume_dir;
    std::ifstream rj(fs::path(opt.out_dir) / "run.json");
    if (!rj) throw std::runtime_error(opt.out_dir + ": no run.json (not a swarm_train output directory)");
    nlohmann::json j;
    rj >> j;
    opt.config_path = (fs::path(opt.out_dir) / "config.yaml").string();
    opt.algo = parseAlgo(j.at("algo_flag").get<std::string>());
    opt.seed = j.at("seed").get<std::uint64_t>();
    if (opt_in.steps == 0) opt.steps = j.at("total_steps").get<long long>();
    opt.attention = j.value("attention", std::string());
    opt.td3 = j.value("td3", -1);
    opt.obs_noise = j.value("obs_noise", -1.0f);
    opt.randomise = j.value("randomise", -1.0f);
    opt.groups = j.value("groups", 0);
    opt.uavs = j.value("uavs", 0);
    opt.uavs_min = j.value("uavs_min", -1);
  }
  TrainConfig cfg = loadTrainConfig(opt.config_path);
  applyOverrides(opt, cfg);
  fs::create_directories(opt.out_dir);
  const fs::path dir(opt.out_dir);
  const std::string commit = gitCommit();
  if (!resuming) {
    writeFileAtomic((dir / "config.yaml").string(), cfg.source_text);
    nlohmann::json j = {{"algo_flag", algoFlag(opt.algo)},
                        {"seed", opt.seed},
                        {"total_steps", cfg.algo.total_steps},
                        {"attention", opt.attention},
                        {"td3", opt.td3},
                        {"obs_noise", opt.obs_noise},
                        {"randomise", opt.randomise},
                        {"groups", opt.groups},
                        {"uavs", opt.uavs},
                        {"uavs_min", opt.uavs_min},
                        {"command", opt.command_line}};
    writeFileAtomic((dir / "run.json").string(), j.dump(2));
  }

  const int N = cfg.env.uavs, G = cfg.env.groups, A = 4;
  const bool use_curriculum = cfg.curriculum.every_steps > 0;
  // Scheduled weights (curriculum, annealed w_coll): the replay keeps each transition's
  // reward terms and is relabelled whenever the weights in force change.
  const bool anneal_coll = cfg.reward.w_coll_anneal_frac > 0.0f && cfg.reward.w_coll > 0.0f;
  const bool scheduled = use_curriculum || anneal_coll;
  const long long total = cfg.algo.total_steps;
  SwarmEnv env(cfg.env, cfg.reward, opt.seed);
  const int D = env.obsDim();
  // Replay observation rows: the actor's D values, then (asymmetric critic) the privileged P.
  const int P = cfg.algo.asymmetric_critic ? SwarmEnv::kPrivDim : 0, DP = D + P;
  EnvConfig eval_cfg = cfg.env;
  eval_cfg.groups = cfg.algo.eval_episodes;
  eval_cfg.obs_noise_pos_m = eval_cfg.obs_noise_rot = eval_cfg.obs_noise_vel_m_s = eval_cfg.obs_noise_omega_rad_s = 0.0f;
  eval_cfg.mass_rand_frac = eval_cfg.motor_tau_rand_frac = 0.0f;
  if (!eval_cfg.eval_disturbance) eval_cfg.disturbance_force_std_n = 0.0f;
  eval_cfg.collision_replay_prob = 0.0f;  // evaluation always starts fresh
  SwarmEnv eval_env(eval_cfg, cfg.reward, opt.seed + 7777);

  LearnerConfig lc = makeLearnerConfig(cfg, opt.algo, D, SwarmEnv::kPrivDim);
  Learner learner(lc, opt.seed);
  nlohmann::json init_actor_json = nullptr;
  if (!cfg.algo.init_actor.empty()) {
    const std::vector<std::uint8_t> raw = readFileBytes(cfg.algo.init_actor);
    const ActorInitInfo info = initActorFrom(std::string(raw.begin(), raw.end()), cfg.algo.init_actor, N, learner.actor());
    learner.actorTarget().params().values() = learner.actor().params().values();
    learner.actorEma().params().values() = learner.actor().params().values();
    if (cfg.algo.anchor_init_alpha > 0.0f) learner.setAnchorFromActor();
    init_actor_json = {{"path", cfg.algo.init_actor},
                       {"fnv1a", fmt::format("{:016x}", info.fnv1a)},
                       {"source_uavs", info.source_uavs},
                       {"neighbour_inputs_zeroed", info.neighbour_inputs_zeroed},
                       {"anchor_init_alpha", cfg.algo.anchor_init_alpha}};
    if (!opt.quiet && !resuming) fmt::print("actor initialised from {} (a {}-UAV run{})\n", cfg.algo.init_actor, info.source_uavs,
                                            info.neighbour_inputs_zeroed ? "; neighbour inputs zeroed" : "");
  }
  ReplayConfig rc;
  rc.capacity_steps = std::max<std::size_t>(1000, cfg.algo.buffer_transitions / static_cast<std::size_t>(N));
  rc.agents = N;
  rc.obs_dim = DP;
  rc.store_reward_terms = scheduled;
  rc.act_dim = A;
  rc.prioritized = lc.prioritized;
  rc.alpha = cfg.algo.per_alpha;
  rc.beta_start = cfg.algo.per_beta_start;
  rc.eps = cfg.algo.per_eps;
  rc.beta_steps = cfg.algo.per_beta_steps > 0
                      ? cfg.algo.per_beta_steps
                      : static_cast<long long>(static_cast<double>(cfg.algo.total_steps) * static_cast<double>(cfg.algo.updates_per_step));
  ReplayBuffer rb(rc);
  ExplorationNoise noise(cfg.algo.noise, G * N * A);
  Rng rng(opt.seed * 7919ULL + 3ULL);

  RunState rs;
  const std::string ckpt = (dir / "checkpoint.bin").string();
  if (resuming) {
    loadCheckpoint(ckpt, rs, learner, rb, rng);
    if (!opt.quiet) fmt::print("resumed {} at env step {} ({} episodes, replay {} rows)\n", opt.out_dir, rs.env_steps, rs.episodes, rb.size());
  }
  if (scheduled) {
    const RewardConfig rw = rewardAt(cfg.curriculum, cfg.reward, rs.env_steps, total);
    env.setReward(rw);
    eval_env.setReward(rw);
  }
  const std::string csv_path = (dir / "episodes.csv").string();
  std::ofstream csv(csv_path, resuming ? std::ios::app : std::ios::trunc);
  if (!resuming) csv << "episode,env_steps,wall_s,reward_mean,swarm_error,slot_error,crashes,length,eval\n";
  std::ofstream eval_csv((dir / "eval.csv").string(), resuming ? std::ios::app : std::ios::trunc);
  if (!resuming) eval_csv << "env_steps,wall_s,updates,swarm_error,slot_error,crash_rate,settle_s,settled,episodes,held,passes\n";

  std::vector<float> actions(static_cast<std::size_t>(G * N * A));
  std::vector<float> obs_prev(static_cast<std::size_t>(G * N * DP));  // agent-major rows of DP
  std::vector<float> obs_next(static_cast<std::size_t>(N * DP));
  Mat obs_act(D, G * N);  // the actor's part of obs_prev
  std::vector<std::uint8_t> order_prev(static_cast<std::size_t>(G * N * N));
  std::vector<std::uint8_t> present_prev(static_cast<std::size_t>(G * N), 1);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const bool pid_warmup = cfg.algo.teacher == "pid" && cfg.algo.warmup_policy == "pid";
  std::vector<float> pid_u(actions.size());
  // Behaviour-cloning set (obs, PID command) of the warm-up, a ring over agent samples.
  const std::size_t bc_cap = static_cast<std::size_t>(std::max<long long>(1, cfg.algo.warmup_random_steps)) * static_cast<std::size_t>(N);
  std::vector<float> bc_obs, bc_act;
  std::size_t bc_size = 0, bc_next = 0;
  if (pid_warmup) {
    bc_obs.resize(bc_cap * static_cast<std::size_t>(D));
    bc_act.resize(bc_cap * 4);
  }
  Mat bc_o(D, cfg.algo.batch), bc_t(A, cfg.algo.batch);
  double bc_credit = 0.0;
  float bc_loss = 0.0f;
  const auto t0 = std::chrono::steady_clock::now();
  const double wall0 = rs.wall_s;
  auto wall = [&] { return wall0 + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  double last_print = -1e9;
  long long last_print_steps = rs.env_steps;
  double last_print_wall = wall();
  long long next_eval = (rs.env_steps / cfg.algo.eval_every_steps + 1) * cfg.algo.eval_every_steps;
  long long next_ckpt = (rs.env_steps / cfg.algo.checkpoint_every_steps + 1) * cfg.algo.checkpoint_every_steps;
  double recent_reward = 0.0, recent_err = 0.0, recent_slot = 0.0;
  int recent_n = 0;
  UpdateStats ust;

  // eval_policy target / ema: evaluation flies (and export writes) a smoothed copy.
  const bool eval_target = cfg.algo.eval_policy != "actor";
  Actor& eval_source = cfg.algo.eval_policy == "ema" ? learner.actorEma() : learner.actorTarget();
  FloatBuffer trained_params;
  auto runEval = [&]() {
    // eval_policy target / ema: fly (and remember) the smoothed parameters, then restore.
    if (eval_target) {
      trained_params = learner.actor().params().values();
      learner.actor().params().values() = eval_source.params().values();
    }
    const EvalResult e = evaluate(learner, eval_env, kEvalSeed);
    rs.last_eval = e;
    const double score = evalScore(e, N);
    if (score < rs.best_score) {
      rs.best_score = score;
      rs.best_step = rs.env_steps;
      rs.best_eval = e;
      rs.best_actor = learner.actor().params().values();
    }
    if (eval_target) rs.last_eval_actor = learner.actor().params().values();
    if (eval_target) learner.actor().params().values() = trained_params;
    if (e.passes() && rs.first_pass_step < 0) {
      rs.first_pass_step = rs.env_steps;
      rs.first_pass_wall_s = wall();
    }
    eval_csv << fmt::format("{},{:.2f},{},{:.5f},{:.5f},{:.3f},{:.3f},{},{},{},{}\n", rs.env_steps, wall(), learner.updates(),
                            e.swarm_error_m, e.slot_error_m, e.crash_rate, e.settle_s, e.settled, e.episodes, e.held,
                            e.passes() ? 1 : 0);
    eval_csv.flush();
    csv << fmt::format("{},{},{:.2f},{:.4f},{:.5f},{:.5f},{},{},1\n", rs.episodes, rs.env_steps, wall(), 0.0,
                       e.swarm_error_m, e.slot_error_m, static_cast<int>(e.crash_rate * e.episodes + 0.5),
                       cfg.env.episode_steps);
    if (!opt.quiet) {
      fmt::print("eval @ {} steps ({:.0f} s): E {:.4f} m, slot err {:.4f} m, crash {:.0f}%, settled {}/{}, held {}/{}, settle {:.2f} s (Q {:.2f}, loss {:.4f}){}\n",
                 rs.env_steps, wall(), e.swarm_error_m, e.slot_error_m, 100.0 * e.crash_rate, e.settled, e.episodes, e.held,
                 e.episodes, e.settle_s, ust.q_mean, ust.critic_loss, e.passes() ? " PASS" : "");
      fmt::print("  tail offsets |e_x| {:.3f} |e_y| {:.3f} |e_z| {:.3f} m, |omega_z| {:.2f} rad/s\n", e.abs_err_tail_m[0],
                 e.abs_err_tail_m[1], e.abs_err_tail_m[2], e.yaw_rate_tail);
      std::fflush(stdout);
    }
  };

  std::string total_steps_note = "step budget";
  while (rs.env_steps < total) {
    for (int g = 0; g < G; ++g) {
      for (int i = 0; i < N; ++i) {
        float* row = &obs_prev[static_cast<std::size_t>((g * N + i) * DP)];
        std::copy(env.obs(g) + i * D, env.obs(g) + (i + 1) * D, row);
        if (P > 0) std::copy(env.priv(g) + i * P, env.priv(g) + (i + 1) * P, row + D);
        obs_act.col(g * N + i) = Eigen::Map<const Vec>(row, D);
      }
      std::copy(env.order(g), env.order(g) + N * N, &order_prev[static_cast<std::size_t>(g * N * N)]);
      std::copy(env.presentMask(g), env.presentMask(g) + N, &present_prev[static_cast<std::size_t>(g * N)]);
    }
    const bool in_warmup = rs.env_steps < cfg.algo.warmup_random_steps;
    if (pid_warmup) env.pidActions(pid_u.data());  // keeps the PID integrators in step
    if (in_warmup && pid_warmup) {
      const bool dagger = rs.env_steps >= cfg.algo.warmup_random_steps / 2;
      if (dagger) {
        const Mat& u = learner.act(obs_act);
        for (int c = 0; c < G * N; ++c)
          for (int k = 0; k < A; ++k) actions[static_cast<std::size_t>(c * A + k)] = u(k, c);
      } else {
        actions = pid_u;
      }
      for (float& a : actions) a = std::clamp(a + cfg.algo.pid_noise * gauss(rng), -1.0f, 1.0f);
    } else if (in_warmup) {
      for (float& a : actions) a = uni(rng);
    } else {
      const Mat& u = learner.act(obs_act);
      for (int c = 0; c < G * N; ++c)
        for (int k = 0; k < A; ++k)
          actions[static_cast<std::size_t>(c * A + k)] = std::clamp(u(k, c) + noise.sample(c * A + k, rs.env_steps, rng), -1.0f, 1.0f);
    }
    // Absent agents (varying N) fly nothing; their stored action is zero like the critic's.
    for (int c = 0; c < G * N; ++c) {
      if (!present_prev[static_cast<std::size_t>(c)]) std::fill_n(&actions[static_cast<std::size_t>(c * A)], A, 0.0f);
    }
    if (pid_warmup && (in_warmup || cfg.algo.bc_during_rl)) {
      for (int c = 0; c < G * N; ++c) {
        if (!present_prev[static_cast<std::size_t>(c)]) continue;
        std::copy(&obs_prev[static_cast<std::size_t>(c * DP)], &obs_prev[static_cast<std::size_t>(c * DP)] + D, &bc_obs[bc_next * static_cast<std::size_t>(D)]);
        std::copy(&pid_u[static_cast<std::size_t>(c * A)], &pid_u[static_cast<std::size_t>(c * A)] + A, &bc_act[bc_next * 4]);
        bc_next = (bc_next + 1) % bc_cap;
        bc_size = std::min(bc_size + 1, bc_cap);
      }
      const float bc_rate = (!in_warmup && cfg.algo.bc_rl_updates_per_step >= 0.0f) ? cfg.algo.bc_rl_updates_per_step
                                                                                  : cfg.algo.bc_updates_per_step;
      bc_credit += static_cast<double>(bc_rate) * G;
      std::uniform_int_distribution<std::size_t> pick(0, bc_size - 1);
      while (bc_credit >= 1.0 && bc_size >= static_cast<std::size_t>(cfg.algo.batch)) {
        bc_credit -= 1.0;
        for (int b = 0; b < cfg.algo.batch; ++b) {
          const std::size_t j = pick(rng);
          bc_o.col(b) = Eigen::Map<const Vec>(&bc_obs[j * static_cast<std::size_t>(D)], D);
          bc_t.col(b) = Eigen::Map<const Vec>(&bc_act[j * 4], A);
        }
        bc_loss = learner.bcUpdate(bc_o, bc_t, cfg.algo.bc_lr, in_warmup);
      }
    }
    env.step(actions.data());
    for (int g = 0; g < G; ++g) {
      const float* next = env.nextObs(g);
      if (P > 0) {
        for (int i = 0; i < N; ++i) {
          std::copy(env.nextObs(g) + i * D, env.nextObs(g) + (i + 1) * D, &obs_next[static_cast<std::size_t>(i * DP)]);
          std::copy(env.nextPriv(g) + i * P, env.nextPriv(g) + (i + 1) * P, &obs_next[static_cast<std::size_t>(i * DP + D)]);
        }
        next = obs_next.data();
      }
      rb.add(&obs_prev[static_cast<std::size_t>(g * N * DP)], &actions[static_cast<std::size_t>(g * N * A)], env.rewards(g),
             next, env.terminal(g), &order_prev[static_cast<std::size_t>(g * N * N)], env.nextOrder(g),
             &present_prev[static_cast<std::size_t>(g * N)], scheduled ? env.rewardTerms(g) : nullptr);
      if (env.done(g)) {
        const EpisodeStats& ep = env.lastEpisode(g);
        ++rs.episodes;
        noise.resetChannels(g * N * A, N * A);
        csv << fmt::format("{},{},{:.2f},{:.4f},{:.5f},{:.5f},{},{},0\n", rs.episodes, rs.env_steps + G, wall(), ep.reward_mean,
                           ep.swarm_error_m, ep.slot_error_m, ep.crashed ? 1 : 0, ep.steps);
        recent_reward += ep.reward_mean;
        recent_err += ep.swarm_error_m;
        recent_slot += ep.slot_error_m;
        ++recent_n;
      }
    }
    const long long steps_before = rs.env_steps;
    rs.env_steps += G;
    const bool curriculum_step =
        use_curriculum && rs.env_steps / cfg.curriculum.every_steps != steps_before / cfg.curriculum.every_steps;
    const bool anneal_step = anneal_coll && collAnnealStage(cfg.reward, rs.env_steps, total) !=
                                                collAnnealStage(cfg.reward, steps_before, total);
    if (curriculum_step || anneal_step) {
      // New weights from now on, and every stored reward relabelled with them.
      const RewardConfig rw = rewardAt(cfg.curriculum, cfg.reward, rs.env_steps, total);
      env.setReward(rw);
      eval_env.setReward(rw);
      rb.relabel(rw);
      if (!opt.quiet && curriculum_step) fmt::print("curriculum @ {}: q_pos {:.3f} q_vel {:.4f} q_act {:.4f} (replay relabelled)\n", rs.env_steps, rw.q_pos, rw.q_vel, rw.q_act);
    }
    if (rs.env_steps >= cfg.algo.warmup_critic_steps && rb.size() * static_cast<std::size_t>(N) >= static_cast<std::size_t>(cfg.algo.batch)) {
      rs.update_credit += static_cast<double>(cfg.algo.updates_per_step) * G;
      const bool actor_on = rs.env_steps >= cfg.algo.warmup_actor_steps;
      learner.setActorLr(actorLrAt(cfg.algo, rs.env_steps));
      while (rs.update_credit >= 1.0) {
        rs.update_credit -= 1.0;
        ust = learner.update(rb, actor_on);
      }
    }
    if (rs.env_steps >= next_eval) {
      next_eval += cfg.algo.eval_every_steps;
      runEval();
      if (cfg.algo.stop_on_pass && rs.last_eval.passes()) {
        if (!opt.quiet) fmt::print("first passing evaluation at {} env steps, {:.1f} s: stopping (algo.stop_on_pass)\n", rs.env_steps, wall());
        break;
      }
    }
    if (rs.env_steps >= next_ckpt) {
      next_ckpt += cfg.algo.checkpoint_every_steps;
      rs.wall_s = wall();
      csv.flush();
      saveCheckpoint(ckpt, rs, learner, rb, rng);
    }
    const double now = wall();
    if (!opt.quiet && now - last_print > 5.0) {
      const double sps = static_cast<double>(rs.env_steps - last_print_steps) / std::max(1e-9, now - last_print_wall);
      const double eta = sps > 0 ? static_cast<double>(total - rs.env_steps) / sps : 0.0;
      fmt::print("steps {:>9} ep {:>6} reward {:>9.2f} E {:.4f} slot {:.4f} | {:>7.0f} steps/s | upd {:>8} | bc {:.4f} | ETA {:>5.0f} s\n",
                 rs.env_steps, rs.episodes, recent_n ? recent_reward / recent_n : 0.0, recent_n ? recent_err / recent_n : 0.0,
                 recent_n ? recent_slot / recent_n : 0.0, sps, learner.updates(), bc_loss, eta);
      std::fflush(stdout);
      recent_reward = recent_err = recent_slot = 0.0;
      recent_n = 0;
      last_print = now;
      last_print_steps = rs.env_steps;
      last_print_wall = now;
    }
  }
  if (next_eval - cfg.algo.eval_every_steps != rs.env_steps) runEval();  // not just evaluated
  if (cfg.algo.stop_on_pass && rs.last_eval.passes()) total_steps_note = "stopped at the first passing evaluation";
  rs.wall_s = wall();
  csv.flush();
  saveCheckpoint(ckpt, rs, learner, rb, rng);

  // Export the final policy when it passes the evaluation (no crash, every episode settled);
  // otherwise the best evaluated one (what flies), not merely the last.
  const EvalResult final_eval = rs.last_eval;
  const bool final_passes = final_eval.episodes > 0 && final_eval.crash_rate == 0.0 && final_eval.settled == final_eval.episodes &&
                            (!cfg.algo.stop_on_pass || final_eval.passes());
  if (final_passes) {
    rs.best_step = rs.env_steps;
    rs.best_eval = final_eval;
    if (eval_target && !rs.last_eval_actor.empty()) learner.actor().params().values() = rs.last_eval_actor;
  } else if (!rs.best_actor.empty()) {
    learner.actor().params().values() = rs.best_actor;
  }
  flight::Provenance prov;
  prov.config_hash = fnv1a(cfg.source_text);
  prov.seed = opt.seed;
  prov.train_steps = static_cast<std::uint64_t>(rs.best_step >= 0 ? rs.best_step : rs.env_steps);
  const std::string an = algoName(opt.algo);
  std::copy(an.begin(), an.end(), prov.algo.begin());
  // Every actor the trainer builds is exportable (.qw v2 carries H and the hidden activation).
  const auto bytes = buildWeightFile(learner.actor(), env.normalisation(), cfg.env.obs, prov);
  writeFileAtomic((dir / "actor.qw").string(), bytes);
  // The same actor in float, for algo.init_actor of a later run.
  writeFileAtomic((dir / "actor_params.bin").string(), serialiseActorParams(learner.actor(), N));
  nlohmann::json m = {
      {"algo", an},
      {"seed", opt.seed},
      {"env_steps", rs.env_steps},
      {"exported_step", prov.train_steps},
      {"exported", final_passes ? "final policy (passes the evaluation)" : "best evaluated policy"},
      {"updates", learner.updates()},
      {"episodes", rs.episodes},
      {"wall_s", rs.wall_s},
      {"git_commit", commit},
      {"config_hash", fmt::format("{:016x}", prov.config_hash)},
      {"command", opt.command_line},
      {"teacher", cfg.algo.teacher},
      {"actor_qw", "actor.qw"},
      {"action_history", cfg.env.action_history},
      {"init_actor", init_actor_json},
      {"first_pass", rs.first_pass_step >= 0 ? nlohmann::json{{"env_steps", rs.first_pass_step}, {"wall_s", rs.first_pass_wall_s}}
                                             : nlohmann::json(nullptr)},
      {"run_end", total_steps_note},
      {"reward_final", {{"q_pos", env.reward().q_pos}, {"q_vel", env.reward().q_vel}, {"q_act", env.reward().q_act},
                        {"w_coll", env.reward().w_coll}}},
      {"collision_aware", {{"w_coll", cfg.reward.w_coll},
                           {"w_coll_anneal_frac", cfg.reward.w_coll_anneal_frac},
                           {"collision_replay_prob", cfg.env.collision_replay_prob},
                           {"collision_replay_back_s", cfg.env.collision_replay_back_s},
                           {"collision_replay_capacity", cfg.env.collision_replay_capacity},
                           {"snapshots_stored", env.collisionSnapshotsStored()},
                           {"episodes_from_snapshot", env.episodesFromSnapshot()}}},
      {"network", {{"actor_hidden", cfg.net.actor_hidden}, {"critic_hidden", cfg.net.critic_hidden},
                   {"dk", cfg.net.dk}, {"dh", cfg.net.dh}, {"attention", cfg.net.attention},
                   {"twin_critics", lc.algo.twin_critics}, {"policy_delay", lc.algo.policy_delay},
                   {"critic_every", cfg.algo.critic_every}, {"actor_every", cfg.algo.actor_every},
                   {"asymmetric_critic", cfg.algo.asymmetric_critic}}},
      {"swarm", {{"uavs", cfg.env.uavs}, {"uavs_min", cfg.env.uavs_min > 0 ? cfg.env.uavs_min : cfg.env.uavs},
                 {"groups", cfg.env.groups}}},
      {"eval_best", evalJson(rs.best_eval)},
      {"eval_final", evalJson(final_eval)},
      {"eval_seed", kEvalSeed},
      {"host_arch", "x86-64-v3"},
      {"config", cfg.source_text}};
  writeFileAtomic((dir / "manifest.json").string(), m.dump(2));
  if (!opt.quiet) {
    fmt::print("done: {} env steps in {:.1f} s; exported step {} (E {:.4f} m, slot {:.4f} m, crash {:.0f}%) -> {}\n", rs.env_steps,
               rs.wall_s, prov.train_steps, rs.best_eval.swarm_error_m, rs.best_eval.slot_error_m, 100.0 * rs.best_eval.crash_rate,
               (dir / "actor.qw").string());
  }
  return 0;
}

}  // namespace trainer
