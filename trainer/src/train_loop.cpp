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
#include <future>
#include <iostream>
#include <sstream>

namespace trainer {
namespace fs = std::filesystem;
namespace {

constexpr std::uint64_t kEvalSeed = 900001;             // same start states for every evaluation
constexpr std::uint32_t kCheckpointMagic = 0x54504b43;  // "CKPT"
constexpr std::uint32_t kCheckpointVersion =
    6;  // 3: replay rows carry the present-agent mask; 4: first pass, reward terms; 5: 8 reward
        // terms (c(d_nn) apart); 6: the actor's moving average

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
  FloatBuffer last_eval_actor;  // eval_policy target: the parameters the last evaluation flew (not
                                // checkpointed)
  long long first_pass_step = -1;  // first evaluation that passes (EvalResult::passes)
  double first_pass_wall_s = -1.0;
};

void saveCheckpoint(const std::string& path, const RunState& rs, const Learner& learner,
                    const ReplayBuffer& rb, const Rng& rng) {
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
  os.write(reinterpret_cast<const char*>(rs.best_actor.data()),
           static_cast<std::streamsize>(nb * sizeof(float)));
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

void loadCheckpoint(const std::string& path, RunState& rs, Learner& learner, ReplayBuffer& rb,
                    Rng& rng) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::runtime_error(path + ": cannot open checkpoint");
  std::uint32_t magic = 0, version = 0;
  is.read(reinterpret_cast<char*>(&magic), 4);
  is.read(reinterpret_cast<char*>(&version), 4);
  if (magic != kCheckpointMagic) throw std::runtime_error(path + ": not a checkpoint");
  if (version != kCheckpointVersion) {
    throw std::runtime_error(path + ": checkpoint format " + std::to_string(version) +
                             ", this swarm_train reads format " +
                             std::to_string(kCheckpointVersion) +
                             " (resume with the trainer that wrote it)");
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
  is.read(reinterpret_cast<char*>(rs.best_actor.data()),
          static_cast<std::streamsize>(nb * sizeof(float)));
  std::uint64_t rl = 0;
  is.read(reinterpret_cast<char*>(&rl), sizeof rl);
  std::string rt(rl, '\0');
  is.read(rt.data(), static_cast<std::streamsize>(rl));
  std::istringstream(rt) >> rng;
  learner.load(is);
  rb.load(is);
}

// Phase 1, setup: the options (from the CLI, or from run.json when resuming) and the
// config with the CLI's overrides applied.
struct ResolvedRun {
  RunOptions opt;
  bool resuming = false;
  TrainConfig cfg;
};

ResolvedRun resolveRun(const RunOptions& cli) {
  ResolvedRun r;
  r.resuming = !cli.resume_dir.empty();
  r.opt = cli;
  if (r.resuming) {
    std::ifstream rj(fs::path(cli.resume_dir) / "run.json");
    if (!rj)
      throw std::runtime_error(cli.resume_dir +
                               ": no run.json (not a swarm_train output directory)");
    nlohmann::json j;
    rj >> j;
    r.opt = resumeOptions(j.get<RunRecord>(), cli, cli.resume_dir);
  }
  r.cfg = loadTrainConfig(r.opt.config_path);
  applyOverrides(r.opt, r.cfg);
  return r;
}

/// One training run, phase by phase: collection (one iteration of every sim group into a
/// replay), the scheduled updates, the bookkeeping after an iteration or chunk (evaluation,
/// checkpoint, progress line), and at the end the export (actor.qw, actor_params.bin,
/// manifest.json). run() drives them on the interleaved or the chunked-lag schedule.
class TrainingRun {
 public:
  explicit TrainingRun(ResolvedRun r);
  int run();

 private:
  // Collection: one step of every group with `policy`, its rows into `sink`, the step
  // counter and (at a scheduled change) the training env's reward weights advanced.
  WeightChange collectIteration(Actor& policy, ReplayBuffer& sink);
  // The learner side of a weight change: evaluation env and replay relabelled.
  void applyWeightsToLearnerSide();
  // Evaluation, checkpoint and progress line; returns true when the run stops here.
  bool afterIteration();
  void runEval();
  void runInterleaved();
  void runChunked();
  int finish();
  // manifest.json: what was run, what was exported, how it evaluated.
  void writeManifest(const flight::Provenance& prov, const EvalResult& final_eval,
                     bool final_passes, const std::string& run_end);
  double wall() const {
    return wall0_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

  RunOptions opt_;
  bool resuming_;
  TrainConfig cfg_;
  fs::path dir_;
  std::string commit_;
  int N_, G_, D_, P_, DP_;
  static constexpr int A = 4;
  bool scheduled_;
  long long total_;
  SwarmEnv env_, eval_env_;
  LearnerConfig lc_;
  Learner learner_;
  nlohmann::json init_actor_json_ = nullptr;
  ReplayConfig rc_;
  ReplayBuffer rb_;
  ExplorationNoise noise_;
  Rng rng_;
  UpdateSchedule schedule_;
  RunState rs_;
  std::string ckpt_;
  std::ofstream csv_, eval_csv_;
  // Collection buffers.
  std::vector<float> actions_, obs_prev_, obs_next_;
  Mat obs_act_;
  std::vector<std::uint8_t> order_prev_, present_prev_;
  std::uniform_real_distribution<float> uni_{-1.0f, 1.0f};
  std::normal_distribution<float> gauss_{0.0f, 1.0f};
  bool pid_warmup_;
  std::vector<float> pid_u_;
  // Behaviour-cloning set (obs, PID command) of the warm-up, a ring over agent samples.
  std::size_t bc_cap_;
  std::vector<float> bc_obs_, bc_act_;
  std::size_t bc_size_ = 0, bc_next_ = 0;
  Mat bc_o_, bc_t_;
  double bc_credit_ = 0.0;
  float bc_loss_ = 0.0f;
  // Clock, logs, counters.
  std::chrono::steady_clock::time_point t0_;
  double wall0_ = 0.0;
  double last_print_ = -1e9;
  long long last_print_steps_ = 0;
  double last_print_wall_ = 0.0;
  long long next_eval_ = 0, next_ckpt_ = 0;
  double recent_reward_ = 0.0, recent_err_ = 0.0, recent_slot_ = 0.0;
  int recent_n_ = 0;
  UpdateStats ust_;
  // eval_policy target / ema: the smoothed actor evaluation flies (and export writes);
  // nullptr for eval_policy actor.
  const Actor* eval_smoothed_;
  FloatBuffer trained_params_;
};

EnvConfig evalEnvConfig(const TrainConfig& cfg) {
  EnvConfig e = cfg.env;
  e.groups = cfg.algo.eval_episodes;
  e.obs_noise_pos_m = e.obs_noise_rot = e.obs_noise_vel_m_s = e.obs_noise_omega_rad_s = 0.0f;
  e.mass_rand_frac = e.motor_tau_rand_frac = 0.0f;
  if (!e.eval_disturbance) e.disturbance_force_std_n = 0.0f;
  e.collision_replay_prob = 0.0f;  // evaluation always starts fresh
  return e;
}

ReplayConfig replayConfig(const TrainConfig& cfg, const LearnerConfig& lc, int obs_row_dim,
                          bool scheduled) {
  const int N = cfg.env.uavs;
  ReplayConfig rc;
  rc.capacity_steps =
      std::max<std::size_t>(1000, cfg.algo.buffer_transitions / static_cast<std::size_t>(N));
  rc.agents = N;
  rc.obs_dim = obs_row_dim;
  rc.store_reward_terms = scheduled;
  rc.act_dim = 4;
  rc.prioritized = lc.prioritized;
  rc.alpha = cfg.algo.per_alpha;
  rc.beta_start = cfg.algo.per_beta_start;
  rc.eps = cfg.algo.per_eps;
  rc.beta_steps = cfg.algo.per_beta_steps > 0
                      ? cfg.algo.per_beta_steps
                      : static_cast<long long>(static_cast<double>(cfg.algo.total_steps) *
                                               static_cast<double>(cfg.algo.updates_per_step));
  return rc;
}

TrainingRun::TrainingRun(ResolvedRun r)
    : opt_(std::move(r.opt)),
      resuming_(r.resuming),
      cfg_(std::move(r.cfg)),
      dir_(opt_.out_dir),
      commit_((fs::create_directories(dir_), gitCommit())),
      N_(cfg_.env.uavs),
      G_(cfg_.env.groups),
      D_(0),
      P_(cfg_.algo.asymmetric_critic ? SwarmEnv::kPrivDim : 0),
      DP_(0),
      scheduled_(hasScheduledWeights(cfg_.curriculum, cfg_.reward)),
      total_(cfg_.algo.total_steps),
      env_(cfg_.env, cfg_.reward, opt_.seed),
      eval_env_(evalEnvConfig(cfg_), cfg_.reward, opt_.seed + 7777),
      lc_(makeLearnerConfig(cfg_, opt_.algo, env_.obsDim(), SwarmEnv::kPrivDim)),
      learner_(lc_, opt_.seed),
      noise_(cfg_.algo.noise, G_ * N_ * A),
      rng_(opt_.seed * 7919ULL + 3ULL),
      schedule_(cfg_.algo, G_, N_),
      pid_warmup_(cfg_.algo.teacher == "pid" && cfg_.algo.warmup_policy == "pid"),
      eval_smoothed_(cfg_.algo.eval_policy == "ema"      ? &learner_.actorEma()
                     : cfg_.algo.eval_policy == "target" ? &learner_.actorTarget()
                                                         : nullptr) {
  if (!resuming_) {
    writeFileAtomic((dir_ / "config.yaml").string(), cfg_.source_text);
    writeFileAtomic((dir_ / "run.json").string(),
                    nlohmann::json(runRecordOf(opt_, total_)).dump(2));
  }
  // Replay observation rows: the actor's D values, then (asymmetric critic) the privileged P.
  D_ = env_.obsDim();
  DP_ = D_ + P_;
  if (!cfg_.algo.init_actor.empty()) {
    const std::vector<std::uint8_t> raw = readFileBytes(cfg_.algo.init_actor);
    const ActorInitInfo info = initActorFrom(std::string(raw.begin(), raw.end()),
                                             cfg_.algo.init_actor, N_, learner_.actor());
    learner_.actorTarget().params().values() = learner_.actor().params().values();
    learner_.actorEma().params().values() = learner_.actor().params().values();
    if (cfg_.algo.anchor_init_alpha > 0.0f) learner_.setAnchorFromActor();
    init_actor_json_ = {{"path", cfg_.algo.init_actor},
                        {"fnv1a", fmt::format("{:016x}", info.fnv1a)},
                        {"source_uavs", info.source_uavs},
                        {"neighbour_inputs_zeroed", info.neighbour_inputs_zeroed},
                        {"anchor_init_alpha", cfg_.algo.anchor_init_alpha}};
    if (!opt_.quiet && !resuming_)
      fmt::print("actor initialised from {} (a {}-UAV run{})\n", cfg_.algo.init_actor,
                 info.source_uavs, info.neighbour_inputs_zeroed ? "; neighbour inputs zeroed" : "");
  }
  rc_ = replayConfig(cfg_, lc_, DP_, scheduled_);
  rb_ = ReplayBuffer(rc_);
  ckpt_ = (dir_ / "checkpoint.bin").string();
  if (resuming_) {
    loadCheckpoint(ckpt_, rs_, learner_, rb_, rng_);
    if (!opt_.quiet)
      fmt::print("resumed {} at env step {} ({} episodes, replay {} rows)\n", opt_.out_dir,
                 rs_.env_steps, rs_.episodes, rb_.size());
  }
  if (scheduled_) {
    const RewardConfig rw = rewardAt(cfg_.curriculum, cfg_.reward, rs_.env_steps, total_);
    env_.setReward(rw);
    eval_env_.setReward(rw);
  }
  const auto mode = resuming_ ? std::ios::app : std::ios::trunc;
  csv_.open((dir_ / "episodes.csv").string(), mode);
  if (!resuming_)
    csv_ << "episode,env_steps,wall_s,reward_mean,swarm_error,slot_error,crashes,length,eval\n";
  eval_csv_.open((dir_ / "eval.csv").string(), mode);
  if (!resuming_)
    eval_csv_ << "env_steps,wall_s,updates,swarm_error,slot_error,crash_rate,settle_s,settled,"
                 "episodes,held,passes\n";

  actions_.resize(static_cast<std::size_t>(G_ * N_ * A));
  obs_prev_.resize(static_cast<std::size_t>(G_ * N_ * DP_));  // agent-major rows of DP
  obs_next_.resize(static_cast<std::size_t>(N_ * DP_));
  obs_act_.resize(D_, G_ * N_);  // the actor's part of obs_prev
  order_prev_.resize(static_cast<std::size_t>(G_ * N_ * N_));
  present_prev_.assign(static_cast<std::size_t>(G_ * N_), 1);
  pid_u_.resize(actions_.size());
  bc_cap_ = static_cast<std::size_t>(std::max<long long>(1, cfg_.algo.warmup_random_steps)) *
            static_cast<std::size_t>(N_);
  if (pid_warmup_) {
    bc_obs_.resize(bc_cap_ * static_cast<std::size_t>(D_));
    bc_act_.resize(bc_cap_ * 4);
  }
  bc_o_.resize(D_, cfg_.algo.batch);
  bc_t_.resize(A, cfg_.algo.batch);
  t0_ = std::chrono::steady_clock::now();
  wall0_ = rs_.wall_s;
  last_print_steps_ = rs_.env_steps;
  last_print_wall_ = wall();
  next_eval_ = (rs_.env_steps / cfg_.algo.eval_every_steps + 1) * cfg_.algo.eval_every_steps;
  next_ckpt_ =
      (rs_.env_steps / cfg_.algo.checkpoint_every_steps + 1) * cfg_.algo.checkpoint_every_steps;
}

WeightChange TrainingRun::collectIteration(Actor& policy, ReplayBuffer& sink) {
  const int G = G_, N = N_, D = D_, P = P_, DP = DP_;
  for (int g = 0; g < G; ++g) {
    for (int i = 0; i < N; ++i) {
      float* row = &obs_prev_[static_cast<std::size_t>((g * N + i) * DP)];
      std::copy(env_.obs(g) + i * D, env_.obs(g) + (i + 1) * D, row);
      if (P > 0) std::copy(env_.priv(g) + i * P, env_.priv(g) + (i + 1) * P, row + D);
      obs_act_.col(g * N + i) = Eigen::Map<const Vec>(row, D);
    }
    std::copy(env_.order(g), env_.order(g) + N * N,
              &order_prev_[static_cast<std::size_t>(g * N * N)]);
    std::copy(env_.presentMask(g), env_.presentMask(g) + N,
              &present_prev_[static_cast<std::size_t>(g * N)]);
  }
  const AlgoConfig& a = cfg_.algo;
  const bool in_warmup = rs_.env_steps < a.warmup_random_steps;
  if (pid_warmup_) env_.pidActions(pid_u_.data());  // keeps the PID integrators in step
  if (in_warmup && pid_warmup_) {
    const bool dagger = rs_.env_steps >= a.warmup_random_steps / 2;
    if (dagger) {
      const Mat& u = policy.forward(obs_act_);
      for (int c = 0; c < G * N; ++c)
        for (int k = 0; k < A; ++k) actions_[static_cast<std::size_t>(c * A + k)] = u(k, c);
    } else {
      actions_ = pid_u_;
    }
    for (float& x : actions_) x = std::clamp(x + a.pid_noise * gauss_(rng_), -1.0f, 1.0f);
  } else if (in_warmup) {
    for (float& x : actions_) x = uni_(rng_);
  } else {
    const Mat& u = policy.forward(obs_act_);
    for (int c = 0; c < G * N; ++c)
      for (int k = 0; k < A; ++k)
        actions_[static_cast<std::size_t>(c * A + k)] =
            std::clamp(u(k, c) + noise_.sample(c * A + k, rs_.env_steps, rng_), -1.0f, 1.0f);
  }
  // Absent agents (varying N) fly nothing; their stored action is zero like the critic's.
  for (int c = 0; c < G * N; ++c) {
    if (!present_prev_[static_cast<std::size_t>(c)])
      std::fill_n(&actions_[static_cast<std::size_t>(c * A)], A, 0.0f);
  }
  // Behaviour cloning of the PID teacher (the interleaved schedule only: it moves the actor).
  if (pid_warmup_ && (in_warmup || a.bc_during_rl)) {
    for (int c = 0; c < G * N; ++c) {
      if (!present_prev_[static_cast<std::size_t>(c)]) continue;
      std::copy(&obs_prev_[static_cast<std::size_t>(c * DP)],
                &obs_prev_[static_cast<std::size_t>(c * DP)] + D,
                &bc_obs_[bc_next_ * static_cast<std::size_t>(D)]);
      std::copy(&pid_u_[static_cast<std::size_t>(c * A)],
                &pid_u_[static_cast<std::size_t>(c * A)] + A, &bc_act_[bc_next_ * 4]);
      bc_next_ = (bc_next_ + 1) % bc_cap_;
      bc_size_ = std::min(bc_size_ + 1, bc_cap_);
    }
    const float bc_rate = (!in_warmup && a.bc_rl_updates_per_step >= 0.0f)
                              ? a.bc_rl_updates_per_step
                              : a.bc_updates_per_step;
    bc_credit_ += static_cast<double>(bc_rate) * G;
    std::uniform_int_distribution<std::size_t> pick(0, bc_size_ - 1);
    while (bc_credit_ >= 1.0 && bc_size_ >= static_cast<std::size_t>(a.batch)) {
      bc_credit_ -= 1.0;
      for (int b = 0; b < a.batch; ++b) {
        const std::size_t j = pick(rng_);
        bc_o_.col(b) = Eigen::Map<const Vec>(&bc_obs_[j * static_cast<std::size_t>(D)], D);
        bc_t_.col(b) = Eigen::Map<const Vec>(&bc_act_[j * 4], A);
      }
      bc_loss_ = learner_.bcUpdate(bc_o_, bc_t_, a.bc_lr, in_warmup);
    }
  }
  env_.step(actions_.data());
  for (int g = 0; g < G; ++g) {
    const float* next = env_.nextObs(g);
    if (P > 0) {
      for (int i = 0; i < N; ++i) {
        std::copy(env_.nextObs(g) + i * D, env_.nextObs(g) + (i + 1) * D,
                  &obs_next_[static_cast<std::size_t>(i * DP)]);
        std::copy(env_.nextPriv(g) + i * P, env_.nextPriv(g) + (i + 1) * P,
                  &obs_next_[static_cast<std::size_t>(i * DP + D)]);
      }
      next = obs_next_.data();
    }
    sink.add(&obs_prev_[static_cast<std::size_t>(g * N * DP)],
             &actions_[static_cast<std::size_t>(g * N * A)], env_.rewards(g), next,
             env_.terminal(g), &order_prev_[static_cast<std::size_t>(g * N * N)], env_.nextOrder(g),
             &present_prev_[static_cast<std::size_t>(g * N)],
             scheduled_ ? env_.rewardTerms(g) : nullptr);
    if (env_.done(g)) {
      const EpisodeStats& ep = env_.lastEpisode(g);
      ++rs_.episodes;
      noise_.resetChannels(g * N * A, N * A);
      csv_ << fmt::format("{},{},{:.2f},{:.4f},{:.5f},{:.5f},{},{},0\n", rs_.episodes,
                          rs_.env_steps + G, wall(), ep.reward_mean, ep.swarm_error_m,
                          ep.slot_error_m, ep.crashed ? 1 : 0, ep.steps);
      recent_reward_ += ep.reward_mean;
      recent_err_ += ep.swarm_error_m;
      recent_slot_ += ep.slot_error_m;
      ++recent_n_;
    }
  }
  const long long steps_before = rs_.env_steps;
  rs_.env_steps += G;
  const WeightChange change =
      weightChangeBetween(cfg_.curriculum, cfg_.reward, steps_before, rs_.env_steps, total_);
  if (change.any()) {
    // New weights from now on (the replay is relabelled on the learner's side).
    const RewardConfig rw = rewardAt(cfg_.curriculum, cfg_.reward, rs_.env_steps, total_);
    env_.setReward(rw);
    if (!opt_.quiet && change.curriculum) {
      fmt::print("curriculum @ {}: q_pos {:.3f} q_vel {:.4f} q_act {:.4f} (replay relabelled)\n",
                 rs_.env_steps, rw.q_pos, rw.q_vel, rw.q_act);
    }
  }
  return change;
}

void TrainingRun::applyWeightsToLearnerSide() {
  // Every stored reward relabelled with the weights now in force (the env already has them).
  eval_env_.setReward(env_.reward());
  rb_.relabel(env_.reward());
}

void TrainingRun::runEval() {
  // eval_policy target / ema: fly (and remember) the smoothed parameters, then restore.
  if (eval_smoothed_ != nullptr) {
    trained_params_ = learner_.actor().params().values();
    learner_.actor().params().values() = eval_smoothed_->params().values();
  }
  const EvalResult e = evaluate(learner_, eval_env_, kEvalSeed);
  rs_.last_eval = e;
  const double score = evalScore(e, N_);
  if (score < rs_.best_score) {
    rs_.best_score = score;
    rs_.best_step = rs_.env_steps;
    rs_.best_eval = e;
    rs_.best_actor = learner_.actor().params().values();
  }
  if (eval_smoothed_ != nullptr) {
    rs_.last_eval_actor = learner_.actor().params().values();
    learner_.actor().params().values() = trained_params_;
  }
  if (e.passes() && rs_.first_pass_step < 0) {
    rs_.first_pass_step = rs_.env_steps;
    rs_.first_pass_wall_s = wall();
  }
  eval_csv_ << fmt::format("{},{:.2f},{},{:.5f},{:.5f},{:.3f},{:.3f},{},{},{},{}\n", rs_.env_steps,
                           wall(), learner_.updates(), e.swarm_error_m, e.slot_error_m,
                           e.crash_rate, e.settle_s, e.settled, e.episodes, e.held,
                           e.passes() ? 1 : 0);
  eval_csv_.flush();
  csv_ << fmt::format("{},{},{:.2f},{:.4f},{:.5f},{:.5f},{},{},1\n", rs_.episodes, rs_.env_steps,
                      wall(), 0.0, e.swarm_error_m, e.slot_error_m,
                      static_cast<int>(e.crash_rate * e.episodes + 0.5), cfg_.env.episode_steps);
  if (!opt_.quiet) {
    fmt::print(
        "eval @ {} steps ({:.0f} s): E {:.4f} m, slot err {:.4f} m, crash {:.0f}%, settled {}/{}, "
        "held {}/{}, settle {:.2f} s (Q {:.2f}, loss {:.4f}){}\n",
        rs_.env_steps, wall(), e.swarm_error_m, e.slot_error_m, 100.0 * e.crash_rate, e.settled,
        e.episodes, e.held, e.episodes, e.settle_s, ust_.q_mean, ust_.critic_loss,
        e.passes() ? " PASS" : "");
    fmt::print("  tail offsets |e_x| {:.3f} |e_y| {:.3f} |e_z| {:.3f} m, |omega_z| {:.2f} rad/s\n",
               e.abs_err_tail_m[0], e.abs_err_tail_m[1], e.abs_err_tail_m[2], e.yaw_rate_tail);
    std::fflush(stdout);
  }
}

bool TrainingRun::afterIteration() {
  if (rs_.env_steps >= next_eval_) {
    next_eval_ += cfg_.algo.eval_every_steps;
    runEval();
    if (cfg_.algo.stop_on_pass && rs_.last_eval.passes()) {
      if (!opt_.quiet)
        fmt::print(
            "first passing evaluation at {} env steps, {:.1f} s: stopping (algo.stop_on_pass)\n",
            rs_.env_steps, wall());
      return true;
    }
  }
  if (rs_.env_steps >= next_ckpt_) {
    next_ckpt_ += cfg_.algo.checkpoint_every_steps;
    rs_.wall_s = wall();
    csv_.flush();
    saveCheckpoint(ckpt_, rs_, learner_, rb_, rng_);
  }
  const double now = wall();
  if (!opt_.quiet && now - last_print_ > 5.0) {
    const double sps = static_cast<double>(rs_.env_steps - last_print_steps_) /
                       std::max(1e-9, now - last_print_wall_);
    const double eta = sps > 0 ? static_cast<double>(total_ - rs_.env_steps) / sps : 0.0;
    fmt::print(
        "steps {:>9} ep {:>6} reward {:>9.2f} E {:.4f} slot {:.4f} | {:>7.0f} steps/s | upd {:>8} "
        "| bc {:.4f} | ETA {:>5.0f} s\n",
        rs_.env_steps, rs_.episodes, recent_n_ ? recent_reward_ / recent_n_ : 0.0,
        recent_n_ ? recent_err_ / recent_n_ : 0.0, recent_n_ ? recent_slot_ / recent_n_ : 0.0, sps,
        learner_.updates(), bc_loss_, eta);
    std::fflush(stdout);
    recent_reward_ = recent_err_ = recent_slot_ = 0.0;
    recent_n_ = 0;
    last_print_ = now;
    last_print_steps_ = rs_.env_steps;
    last_print_wall_ = now;
  }
  return false;
}

// The interleaved schedule (algo.chunk_steps 0): each iteration's rows go straight into
// the replay, then its updates run on it (the actor acts with every update so far).
void TrainingRun::runInterleaved() {
  while (rs_.env_steps < total_) {
    if (collectIteration(learner_.actor(), rb_).any()) applyWeightsToLearnerSide();
    const int n = schedule_.due(rs_.env_steps, rb_.size(), rs_.update_credit);
    const bool actor_on = schedule_.actorOn(rs_.env_steps);
    if (n > 0) learner_.followLrSchedule(rs_.env_steps);
    for (int u = 0; u < n; ++u) ust_ = learner_.update(rb_, actor_on);
    if (afterIteration()) return;
  }
}

// The chunked-lag schedule (algo.chunk_steps > 0, run_phases.hpp): the collector flies a
// snapshot of the actor into a staging replay while the learner runs the chunk's planned
// updates on the main replay; at the chunk's end the rows join the replay, a weight
// change relabels it, the snapshot catches up, then evaluation and checkpoint.
void TrainingRun::runChunked() {
  const int iterations = chunkIterations(cfg_.algo.chunk_steps, G_);
  ReplayConfig sc = rc_;
  sc.capacity_steps = static_cast<std::size_t>(iterations) * static_cast<std::size_t>(G_);
  sc.prioritized = false;
  ReplayBuffer staging(sc);
  Actor collect_actor = learner_.actor();
  // The learning rates (algo.actor_lr_end, critic_lr_end) follow each iteration's env step, taken
  // from the chunk's start before the threads begin (the collector moves rs_.env_steps).
  auto learn = [this](const ChunkPlan& plan, long long chunk_start) {
    for (int i = 0; i < plan.iterations; ++i) {
      if (plan.updates[static_cast<std::size_t>(i)] > 0)
        learner_.followLrSchedule(chunk_start + static_cast<long long>(i) * G_);
      for (int u = 0; u < plan.updates[static_cast<std::size_t>(i)]; ++u)
        ust_ = learner_.update(rb_, plan.actor_on[static_cast<std::size_t>(i)] != 0);
    }
  };
  while (rs_.env_steps < total_) {
    const long long chunk_start = rs_.env_steps;
    const ChunkPlan plan =
        planChunk(schedule_, iterations, G_, rs_.env_steps, total_, rb_.size(), rs_.update_credit);
    bool weights_changed = false;
    auto collect = [&] {
      for (int i = 0; i < plan.iterations; ++i)
        weights_changed = collectIteration(collect_actor, staging).any() || weights_changed;
    };
    if (cfg_.algo.threads == 2) {
      // The learner on a second thread; the collector here. They share nothing until the
      // future's get() (the env, staging, collection RNG and snapshot are the collector's;
      // the learner, its RNG and the replay are the learner's).
      std::future<void> learner_done =
          std::async(std::launch::async, learn, std::cref(plan), chunk_start);
      try {
        collect();
      } catch (...) {
        learner_done.wait();
        throw;
      }
      learner_done.get();
    } else {
      collect();
      learn(plan, chunk_start);
    }
    rb_.append(staging);
    staging.clear();
    if (weights_changed) applyWeightsToLearnerSide();
    collect_actor.params().values() = learner_.actor().params().values();
    if (afterIteration()) return;
  }
}

// Export: the final policy when it passes the evaluation (no crash, every episode
// settled), otherwise the best evaluated one (what flies), not merely the last; then
// actor.qw, actor_params.bin and manifest.json.
int TrainingRun::finish() {
  std::string run_end = "step budget";
  if (next_eval_ - cfg_.algo.eval_every_steps != rs_.env_steps) runEval();  // not just evaluated
  if (cfg_.algo.stop_on_pass && rs_.last_eval.passes())
    run_end = "stopped at the first passing evaluation";
  rs_.wall_s = wall();
  csv_.flush();
  saveCheckpoint(ckpt_, rs_, learner_, rb_, rng_);

  const EvalResult final_eval = rs_.last_eval;
  const bool final_passes = finalEvalExported(final_eval, cfg_.algo.stop_on_pass);
  if (final_passes) {
    rs_.best_step = rs_.env_steps;
    rs_.best_eval = final_eval;
    if (eval_smoothed_ != nullptr && !rs_.last_eval_actor.empty())
      learner_.actor().params().values() = rs_.last_eval_actor;
  } else if (!rs_.best_actor.empty()) {
    learner_.actor().params().values() = rs_.best_actor;
  }
  flight::Provenance prov;
  prov.config_hash = fnv1a(cfg_.source_text);
  prov.seed = opt_.seed;
  prov.train_steps = static_cast<std::uint64_t>(rs_.best_step >= 0 ? rs_.best_step : rs_.env_steps);
  const std::string an = algoName(opt_.algo);
  std::copy(an.begin(), an.end(), prov.algo.begin());
  // Every actor the trainer builds is exportable (.qw v2 carries H and the hidden activation).
  const auto bytes = buildWeightFile(learner_.actor(), env_.normalisation(), cfg_.env.obs, prov);
  writeFileAtomic((dir_ / "actor.qw").string(), bytes);
  // The same actor in float, for algo.init_actor of a later run.
  writeFileAtomic((dir_ / "actor_params.bin").string(), serialiseActorParams(learner_.actor(), N_));
  writeManifest(prov, final_eval, final_passes, run_end);
  if (!opt_.quiet) {
    fmt::print(
        "done: {} env steps in {:.1f} s; exported step {} (E {:.4f} m, slot {:.4f} m, crash "
        "{:.0f}%) -> {}\n",
        rs_.env_steps, rs_.wall_s, prov.train_steps, rs_.best_eval.swarm_error_m,
        rs_.best_eval.slot_error_m, 100.0 * rs_.best_eval.crash_rate, (dir_ / "actor.qw").string());
  }
  return 0;
}

void TrainingRun::writeManifest(const flight::Provenance& prov, const EvalResult& final_eval,
                                bool final_passes, const std::string& run_end) {
  const TrainConfig& cfg = cfg_;
  const std::string an = algoName(opt_.algo);
  nlohmann::json m = {
      {"algo", an},
      {"seed", opt_.seed},
      {"env_steps", rs_.env_steps},
      {"exported_step", prov.train_steps},
      {"exported", final_passes ? "final policy (passes the evaluation)" : "best evaluated policy"},
      {"updates", learner_.updates()},
      {"episodes", rs_.episodes},
      {"wall_s", rs_.wall_s},
      {"git_commit", commit_},
      {"config_hash", fmt::format("{:016x}", prov.config_hash)},
      {"command", opt_.command_line},
      {"teacher", cfg.algo.teacher},
      {"actor_qw", "actor.qw"},
      {"action_history", cfg.env.action_history},
      {"init_actor", init_actor_json_},
      {"first_pass", rs_.first_pass_step >= 0 ? nlohmann::json{{"env_steps", rs_.first_pass_step},
                                                               {"wall_s", rs_.first_pass_wall_s}}
                                              : nlohmann::json(nullptr)},
      {"run_end", run_end},
      {"reward_final",
       {{"q_pos", env_.reward().q_pos},
        {"q_vel", env_.reward().q_vel},
        {"q_act", env_.reward().q_act},
        {"w_coll", env_.reward().w_coll}}},
      {"collision_aware",
       {{"w_coll", cfg.reward.w_coll},
        {"w_coll_anneal_frac", cfg.reward.w_coll_anneal_frac},
        {"collision_replay_prob", cfg.env.collision_replay_prob},
        {"collision_replay_back_s", cfg.env.collision_replay_back_s},
        {"collision_replay_capacity", cfg.env.collision_replay_capacity},
        {"snapshots_stored", env_.collisionSnapshotsStored()},
        {"episodes_from_snapshot", env_.episodesFromSnapshot()}}},
      {"network",
       {{"actor_hidden", cfg.net.actor_hidden},
        {"critic_hidden", cfg.net.critic_hidden},
        {"dk", cfg.net.dk},
        {"dh", cfg.net.dh},
        {"attention", cfg.net.attention},
        {"twin_critics", lc_.algo.twin_critics},
        {"policy_delay", lc_.algo.policy_delay},
        {"critic_every", cfg.algo.critic_every},
        {"actor_every", cfg.algo.actor_every},
        {"asymmetric_critic", cfg.algo.asymmetric_critic}}},
      {"schedule", {{"chunk_steps", cfg.algo.chunk_steps}, {"threads", cfg.algo.threads}}},
      {"swarm",
       {{"uavs", cfg.env.uavs},
        {"uavs_min", cfg.env.uavs_min > 0 ? cfg.env.uavs_min : cfg.env.uavs},
        {"groups", cfg.env.groups}}},
      {"eval_best", rs_.best_eval},
      {"eval_final", final_eval},
      {"eval_seed", kEvalSeed},
      {"host_arch", "x86-64-v3"},
      {"config", cfg.source_text}};
  writeFileAtomic((dir_ / "manifest.json").string(), m.dump(2));
}

int TrainingRun::run() {
  if (cfg_.algo.chunk_steps > 0) {
    runChunked();
  } else {
    runInterleaved();
  }
  return finish();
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
        for (int k = 0; k < 3; ++k)
          r.abs_err_tail_m[static_cast<std::size_t>(k)] +=
              std::fabs(ep.err_tail_m[static_cast<std::size_t>(k)]);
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

int runTraining(const RunOptions& opt) {
  ResolvedRun r = resolveRun(opt);
  const std::string pre = r.cfg.algo.pretrain_config;
  if (!pre.empty()) {
    const fs::path dir = fs::path(r.opt.out_dir) / "pretrain";
    const fs::path params = dir / "actor_params.bin";
    if (!fs::exists(params)) {
      RunOptions p;
      p.config_path = pre;
      p.out_dir = dir.string();
      p.algo = r.opt.algo;
      p.seed = r.opt.seed;
      p.quiet = r.opt.quiet;
      p.command_line = r.opt.command_line + "  [pretrain stage: algo.pretrain_config " + pre + "]";
      if (!r.opt.quiet)
        fmt::print("pretrain: the initial actor from {} ({}, seed {}) in {}\n", pre,
                   algoFlag(p.algo), p.seed, dir.string());
      TrainingRun pre_run(resolveRun(p));
      const int rc = pre_run.run();
      if (rc != 0)
        throw std::runtime_error("pretrain stage " + pre + " ended with exit code " +
                                 std::to_string(rc));
    }
    r.cfg.algo.init_actor = params.string();
  }
  TrainingRun run(std::move(r));
  return run.run();
}

}  // namespace trainer
