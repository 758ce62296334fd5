#include <trainer/config.hpp>

#include <yaml-cpp/yaml.h>

#include "sim/yaml_util.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace trainer {
namespace {

// The strict node checks are the shared ones (sim/yaml_util.hpp): one-line errors
// "<file>: <key>: <reason>", unknown and repeated keys refused. What is the trainer's own
// is the key tables below: each section maps its keys to setters.
using Ctx = sim::detail::YamlChecks;

using Setter = std::function<void(const YAML::Node&, const std::string& key)>;

template <typename T>
Setter num(const Ctx& c, T* dst, double lo, double hi) {
  return [&c, dst, lo, hi](const YAML::Node& n, const std::string& key) {
    const double v = c.numberNode(n, key, lo, hi);
    // The cast below would truncate 1.9 to 1; a whole number in any notation (1e6) is fine.
    if constexpr (std::is_integral_v<T>) {
      if (v != std::floor(v)) c.fail(key, "value " + n.Scalar() + " is not an integer");
    }
    *dst = static_cast<T>(v);
  };
}

Setter flag(const Ctx& c, bool* dst) {
  return [&c, dst](const YAML::Node& n, const std::string& key) { *dst = c.booleanNode(n, key); };
}

Setter transitProfile(const Ctx& c, flight::TransitProfile* dst) {
  return [&c, dst](const YAML::Node& n, const std::string& key) {
    const std::string v = c.stringNode(n, key);
    if (flight::parseTransitProfile(v.c_str(), dst) != flight::Status::kOk)
      c.fail(key, "must be s-curve or min-jerk, not '" + v + "'");
  };
}

// env.state_input: "tracking" (v_ref, v - v_ref) or "absolute" (p, v), observation.hpp.
Setter stateInput(const Ctx& c, flight::StateInput* dst) {
  return [&c, dst](const YAML::Node& n, const std::string& key) {
    const std::string v = c.stringNode(n, key);
    if (v == "tracking") {
      *dst = flight::StateInput::kTracking;
    } else if (v == "absolute") {
      *dst = flight::StateInput::kAbsolute;
    } else {
      c.fail(key, "must be tracking or absolute, not '" + v + "'");
    }
  };
}

Setter intList(const Ctx& c, std::vector<int>* dst) {
  return [&c, dst](const YAML::Node& n, const std::string& key) {
    if (!n.IsSequence() || n.size() < 1 || n.size() > 4)
      c.fail(key, "must be a list of 1-4 widths");
    dst->clear();
    for (const auto& e : n) {
      dst->push_back(static_cast<int>(c.integerNode(e, key, 1, 256)));  // flight core capacity
    }
  };
}

void applySection(const Ctx& c, const YAML::Node& node, const std::string& section,
                  const std::map<std::string, Setter>& setters) {
  if (!node) return;
  if (!node.IsMap()) c.fail(section, "must be a map");
  c.checkKeys(node, section, [&setters](const std::string& k) { return setters.count(k) > 0; });
  for (const auto& kv : node) {
    const std::string& key = kv.first.Scalar();
    setters.at(key)(kv.second, section + "." + key);
  }
}

}  // namespace

TrainConfig loadTrainConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  TrainConfig cfg;
  cfg.source_text = ss.str();
  YAML::Node root;
  try {
    root = YAML::Load(cfg.source_text);
  } catch (const YAML::Exception& e) {
    Ctx{path}.fail("(file)", std::string("YAML parse error: ") + e.what());
  }
  const Ctx c{path};
  if (!root.IsMap()) c.fail("document", "must be a mapping");
  c.checkKeys(root, "document", [](const std::string& k) {
    return k == "env" || k == "reward" || k == "network" || k == "algo" || k == "name" ||
           k == "description";
  });
  for (const char* k : {"name", "description"}) {
    // Never read, but a mapping here would hide whatever it holds (repeated or bogus keys).
    const YAML::Node n = root[k];
    if (n && !n.IsScalar() && !n.IsNull()) c.fail(k, "must be a string");
  }
  EnvConfig& e = cfg.env;
  std::vector<int> centre_dummy;
  applySection(c, root["env"], "env",
               {{"uavs", num(c, &e.uavs, 1, 32)},
                {"uavs_min", num(c, &e.uavs_min, 0, 32)},
                {"groups", num(c, &e.groups, 1, 64)},
                {"episode_steps", num(c, &e.episode_steps, 10, 100000)},
                {"radius_m", num(c, &e.radius_m, 0.05, 2.0)},
                {"centre_x_m", num(c, &e.centre_m[0], -2.5, 2.5)},
                {"centre_y_m", num(c, &e.centre_m[1], -2.5, 2.5)},
                {"centre_z_m", num(c, &e.centre_m[2], 0.2, 2.8)},
                {"spawn_half_width_m", num(c, &e.spawn_half_width_m, 0.0, 2.9)},
                {"spawn_z_min_m", num(c, &e.spawn_z_min_m, 0.0, 2.9)},
                {"spawn_z_max_m", num(c, &e.spawn_z_max_m, 0.0, 2.9)},
                {"min_separation_m", num(c, &e.min_separation_m, 0.0, 2.0)},
                {"comm_radius_m", num(c, &e.obs.comm_radius_m, 0.1, 10.0)},
                {"goal_clip_m", num(c, &e.obs.goal_clip_m, 0.1, 10.0)},
                {"obs_noise_pos_m", num(c, &e.obs_noise_pos_m, 0.0, 1.0)},
                {"obs_noise_rot", num(c, &e.obs_noise_rot, 0.0, 1.0)},
                {"obs_noise_vel_m_s", num(c, &e.obs_noise_vel_m_s, 0.0, 1.0)},
                {"obs_noise_omega_rad_s", num(c, &e.obs_noise_omega_rad_s, 0.0, 5.0)},
                {"mass_rand_frac", num(c, &e.mass_rand_frac, 0.0, 0.5)},
                {"motor_tau_rand_frac", num(c, &e.motor_tau_rand_frac, 0.0, 0.9)},
                {"rebuild_episodes", num(c, &e.rebuild_episodes, 1, 100000)},
                {"motor_lag", flag(c, &e.motor_lag)},
                {"action_history", num(c, &e.action_history, 0, flight::kMaxActionHistory)},
                {"goal_obs_scale", num(c, &e.goal_obs_scale, 0.1, 100.0)},
                {"init_around_slot", flag(c, &e.init_around_slot)},
                {"init_at_slot_frac", num(c, &e.init_at_slot_frac, 0.0, 1.0)},
                {"init_pos_m", num(c, &e.init_pos_m, 0.0, 1.0)},
                {"init_tilt_max_rad", num(c, &e.init_tilt_max_rad, 0.0, 3.1416)},
                {"init_vel_m_s", num(c, &e.init_vel_m_s, 0.0, 5.0)},
                {"init_omega_rad_s", num(c, &e.init_omega_rad_s, 0.0, 20.0)},
                {"disturbance_force_std_n", num(c, &e.disturbance_force_std_n, 0.0, 1.0)},
                {"eval_disturbance", flag(c, &e.eval_disturbance)},
                {"terminate_dist_m", num(c, &e.terminate_dist_m, 0.0, 10.0)},
                {"max_tilt_rad", num(c, &e.max_tilt_rad, 0.1, 3.1416)},
                {"collision_replay_prob", num(c, &e.collision_replay_prob, 0.0, 1.0)},
                {"collision_replay_back_s", num(c, &e.collision_replay_back_s, 0.01, 10.0)},
                {"collision_replay_capacity", num(c, &e.collision_replay_capacity, 1, 100000)},
                {"topology_event_prob", num(c, &e.topology_event_prob, 0.0, 1.0)},
                {"topology_event_step_min", num(c, &e.topology_event_step_min, 1, 1000000)},
                {"topology_event_step_max", num(c, &e.topology_event_step_max, 1, 1000000)},
                {"topology_join_frac", num(c, &e.topology_join_frac, 0.0, 1.0)},
                {"fixed_step_s", num(c, &e.fixed_step_s, 0.0005, 0.01)},
                {"transit", flag(c, &e.transit)},
                {"transit_prob", num(c, &e.transit_prob, 0.0, 1.0)},
                {"transit_speed_m_s", num(c, &e.transit_cfg.max_speed_m_s, 0.05, 5.0)},
                {"transit_accel_m_s2", num(c, &e.transit_cfg.max_accel_m_s2, 0.05, 20.0)},
                {"transit_jerk_m_s3", num(c, &e.transit_cfg.max_jerk_m_s3, 0.5, 1000.0)},
                {"transit_profile", transitProfile(c, &e.transit_cfg.profile)},
                {"goal_lead_s", num(c, &e.obs.goal_lead_s, 0.0, 2.0)},
                {"state_input", stateInput(c, &e.obs.state_input)}});
  RewardConfig& r = cfg.reward;
  applySection(c, root["reward"], "reward",
               {{"scale", num(c, &r.scale, 0.0, 1000.0)},
                {"alive_bonus", num(c, &r.alive_bonus, -100.0, 100.0)},
                {"crash_penalty", num(c, &r.crash_penalty, 0.0, 1e6)},
                {"w_goal", num(c, &r.w_goal, 0.0, 1e4)},
                {"w_step", num(c, &r.w_step, 0.0, 1e5)},
                {"w_alt", num(c, &r.w_alt, 0.0, 1e4)},
                {"w_vel", num(c, &r.w_vel, 0.0, 1e4)},
                {"w_att", num(c, &r.w_att, 0.0, 1e4)},
                {"w_ang", num(c, &r.w_ang, 0.0, 1e4)},
                {"w_yaw", num(c, &r.w_yaw, 0.0, 1e4)},
                {"l_psi", num(c, &r.l_psi, 0.0, 100.0)},
                {"w_act", num(c, &r.w_act, 0.0, 1e4)},
                {"w_coll", num(c, &r.w_coll, 0.0, 1e5)},
                {"coll_d_min_m", num(c, &r.coll_d_min_m, 0.0, 2.0)},
                {"coll_d_avoid_m", num(c, &r.coll_d_avoid_m, 0.0, 2.0)},
                {"w_coll_anneal_frac", num(c, &r.w_coll_anneal_frac, 0.0, 1.0)},
                {"q_pos", num(c, &r.q_pos, 0.0, 1e4)},
                {"q_ori", num(c, &r.q_ori, 0.0, 1e4)},
                {"q_vel", num(c, &r.q_vel, 0.0, 1e4)},
                {"q_omega", num(c, &r.q_omega, 0.0, 1e4)},
                {"q_act", num(c, &r.q_act, 0.0, 1e4)},
                {"q_yaw_rate", num(c, &r.q_yaw_rate, 0.0, 1e4)},
                {"w_precision", num(c, &r.w_precision, 0.0, 1e4)},
                {"precision_sigma_m", num(c, &r.precision_sigma_m, 1e-3, 2.0)},
                {"ori_cost",
                 [&c, &r](const YAML::Node& v, const std::string& key) {
                   const std::string k = c.stringNode(v, key);
                   if (k != "quat" && k != "tilt") c.fail(key, "quat or tilt");
                   r.ori_tilt_only = k == "tilt";
                 }},
                {"curriculum_every_steps", num(c, &cfg.curriculum.every_steps, 0, 1e10)},
                {"curriculum_pos_factor", num(c, &cfg.curriculum.pos_factor, 1.0, 10.0)},
                {"curriculum_pos_cap", num(c, &cfg.curriculum.pos_cap, 0.0, 1e4)},
                {"curriculum_vel_act_factor", num(c, &cfg.curriculum.vel_act_factor, 1.0, 10.0)},
                {"curriculum_vel_act_cap", num(c, &cfg.curriculum.vel_act_cap, 0.0, 1e4)}});
  if (r.coll_d_avoid_m <= r.coll_d_min_m)
    c.fail("reward.coll_d_avoid_m", "must exceed coll_d_min_m");
  if (r.w_coll_anneal_frac > 0.0f && r.w_coll == 0.0f)
    c.fail("reward.w_coll_anneal_frac", "anneals w_coll, which is 0");
  NetworkConfig& n = cfg.net;
  applySection(c, root["network"], "network",
               {{"actor_hidden", intList(c, &n.actor_hidden)},
                {"critic_hidden", intList(c, &n.critic_hidden)},
                {"dk", num(c, &n.dk, 1, 32)},
                {"actor_activation",
                 [&c, &n](const YAML::Node& v, const std::string& key) {
                   n.actor_activation = c.stringNode(v, key);
                   if (n.actor_activation != "relu" && n.actor_activation != "tanh")
                     c.fail(key, "relu or tanh");
                 }},
                {"critic_activation",
                 [&c, &n](const YAML::Node& v, const std::string& key) {
                   n.critic_activation = c.stringNode(v, key);
                   if (n.critic_activation != "relu" && n.critic_activation != "tanh")
                     c.fail(key, "relu or tanh");
                 }},
                {"dh", num(c, &n.dh, 1, 32)},
                {"attention", [&c, &n](const YAML::Node& v, const std::string& key) {
                   n.attention = c.stringNode(v, key);
                   if (n.attention != "distance" && n.attention != "kinematic")
                     c.fail(key, "distance or kinematic");
                 }}});
  if (n.actor_hidden.size() != 2)
    c.fail("network.actor_hidden", "the flight core actor has exactly 2 hidden layers");
  AlgoConfig& a = cfg.algo;
  applySection(
      c, root["algo"], "algo",
      {{"teacher",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          a.teacher = c.stringNode(v, key);
          if (a.teacher != "none" && a.teacher != "pid") c.fail(key, "none or pid");
        }},
       {"critic_every", num(c, &a.critic_every, 0, 1000)},
       {"actor_every", num(c, &a.actor_every, 0, 100000)},
       {"asymmetric_critic", flag(c, &a.asymmetric_critic)},
       {"threads", num(c, &a.threads, 1, 2)},
       {"chunk_steps", num(c, &a.chunk_steps, 0, 1e6)},
       {"stop_on_pass", flag(c, &a.stop_on_pass)},
       {"eval_policy",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          a.eval_policy = c.stringNode(v, key);
          if (a.eval_policy != "actor" && a.eval_policy != "target" && a.eval_policy != "ema") {
            c.fail(key, "actor, target or ema");
          }
        }},
       {"critic_init_q", num(c, &a.critic_init_q, -1e6, 1e6)},
       {"anchor_init_alpha", num(c, &a.anchor_init_alpha, 0.0, 1e6)},
       {"eval_ema_tau", num(c, &a.eval_ema_tau, 1e-6, 1.0)},
       {"actor_lr_end", num(c, &a.actor_lr_end, 1e-7, 1.0)},
       {"actor_lr_anneal_steps", num(c, &a.actor_lr_anneal_steps, 1, 1e10)},
       {"critic_lr_end", num(c, &a.critic_lr_end, 1e-7, 1.0)},
       {"critic_lr_anneal_steps", num(c, &a.critic_lr_anneal_steps, 1, 1e10)},
       {"init_actor",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          a.init_actor = c.stringNode(v, key);
          if (a.init_actor.empty())
            c.fail(key, "empty path (leave the key out for a random initialisation)");
        }},
       {"pretrain_config",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          a.pretrain_config = c.stringNode(v, key);
          if (a.pretrain_config.empty())
            c.fail(key, "empty path (leave the key out for no pretrain stage)");
        }},
       {"gamma", num(c, &a.gamma, 0.0, 0.9999)},
       {"tau", num(c, &a.tau, 1e-5, 1.0)},
       {"actor_lr", num(c, &a.actor_lr, 1e-7, 1.0)},
       {"critic_lr", num(c, &a.critic_lr, 1e-7, 1.0)},
       {"batch", num(c, &a.batch, 1, 8192)},
       {"buffer_transitions", num(c, &a.buffer_transitions, 1000, 2e7)},
       {"warmup_random_steps", num(c, &a.warmup_random_steps, 0, 1e9)},
       {"warmup_critic_steps", num(c, &a.warmup_critic_steps, 0, 1e9)},
       {"warmup_policy",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          a.warmup_policy = c.stringNode(v, key);
          if (a.warmup_policy != "random" && a.warmup_policy != "pid") c.fail(key, "random or pid");
        }},
       {"pid_noise", num(c, &a.pid_noise, 0.0, 1.0)},
       {"bc_updates_per_step", num(c, &a.bc_updates_per_step, 0.0, 64.0)},
       {"bc_lr", num(c, &a.bc_lr, 1e-7, 1.0)},
       {"bc_during_rl", flag(c, &a.bc_during_rl)},
       {"bc_rl_updates_per_step", num(c, &a.bc_rl_updates_per_step, -1.0, 64.0)},
       {"warmup_actor_steps", num(c, &a.warmup_actor_steps, 0, 1e9)},
       {"updates_per_step", num(c, &a.updates_per_step, 0.01, 64.0)},
       {"twin_critics", flag(c, &a.twin_critics)},
       {"policy_delay", num(c, &a.policy_delay, 1, 100)},
       {"target_noise", num(c, &a.target_noise, 0.0, 2.0)},
       {"target_noise_clip", num(c, &a.target_noise_clip, 0.0, 2.0)},
       {"grad_clip", num(c, &a.grad_clip, 0.0, 1e6)},
       {"weight_decay", num(c, &a.weight_decay, 0.0, 1.0)},
       {"noise_kind",
        [&c, &a](const YAML::Node& v, const std::string& key) {
          const std::string k = c.stringNode(v, key);
          if (k == "gaussian")
            a.noise.kind = NoiseKind::kGaussian;
          else if (k == "ou")
            a.noise.kind = NoiseKind::kOu;
          else
            c.fail(key, "gaussian or ou");
        }},
       {"noise_sigma_start", num(c, &a.noise.sigma_start, 0.0, 2.0)},
       {"noise_sigma_end", num(c, &a.noise.sigma_end, 0.0, 2.0)},
       {"noise_anneal_steps", num(c, &a.noise.anneal_steps, 0, 1e10)},
       {"noise_ou_theta", num(c, &a.noise.ou_theta, 0.0, 1.0)},
       {"per_alpha", num(c, &a.per_alpha, 0.0, 1.0)},
       {"per_beta_start", num(c, &a.per_beta_start, 0.0, 1.0)},
       {"per_beta_steps", num(c, &a.per_beta_steps, 0, 1e10)},
       {"per_eps", num(c, &a.per_eps, 1e-12, 1.0)},
       {"eval_every_steps", num(c, &a.eval_every_steps, 1, 1e10)},
       {"eval_episodes", num(c, &a.eval_episodes, 1, 64)},
       {"checkpoint_every_steps", num(c, &a.checkpoint_every_steps, 1, 1e10)},
       {"total_steps", num(c, &a.total_steps, 1, 1e10)}});
  if (a.teacher == "none") {
    if (a.warmup_policy == "pid")
      c.fail("algo.warmup_policy", "pid needs algo.teacher: pid (the config says none)");
    if (a.bc_during_rl)
      c.fail("algo.bc_during_rl",
             "behaviour cloning needs algo.teacher: pid (the config says none)");
    if (a.bc_updates_per_step > 0.0f)
      c.fail("algo.bc_updates_per_step",
             "behaviour cloning needs algo.teacher: pid (the config says none)");
  }
  if ((a.critic_every > 0) != (a.actor_every > 0))
    c.fail("algo.actor_every", "critic_every and actor_every go together");
  if (a.critic_every > 0) {
    if (a.actor_every % a.critic_every != 0)
      c.fail("algo.actor_every", "must be a multiple of critic_every");
    a.updates_per_step = 1.0f / static_cast<float>(a.critic_every);
    a.policy_delay = a.actor_every / a.critic_every;
  }
  if (a.threads == 2 && a.chunk_steps == 0) {
    c.fail("algo.threads", "2 needs algo.chunk_steps > 0 (the lagged schedule both threads share)");
  }
  if (a.chunk_steps > 0 && a.warmup_policy == "pid") {
    c.fail("algo.chunk_steps",
           "the lagged schedule cannot run warmup_policy: pid (behaviour cloning moves the actor "
           "during collection)");
  }
  if (a.anchor_init_alpha > 0.0f && a.init_actor.empty() && a.pretrain_config.empty()) {
    c.fail("algo.anchor_init_alpha",
           "anchors to algo.init_actor (or pretrain_config), neither of which is set");
  }
  if (!a.init_actor.empty() && !a.pretrain_config.empty()) {
    c.fail("algo.pretrain_config", "is an alternative to algo.init_actor; set one of them");
  }
  if (a.actor_lr_end >= 0.0f && a.actor_lr_anneal_steps <= a.warmup_actor_steps) {
    c.fail("algo.actor_lr_anneal_steps", "must exceed warmup_actor_steps when actor_lr_end is set");
  }
  if (a.critic_lr_end >= 0.0f && a.critic_lr_anneal_steps <= a.warmup_critic_steps) {
    c.fail("algo.critic_lr_anneal_steps",
           "must exceed warmup_critic_steps when critic_lr_end is set");
  }
  e.pid_teacher = a.teacher == "pid";
  if (e.spawn_z_max_m < e.spawn_z_min_m) c.fail("env.spawn_z_max_m", "must be >= spawn_z_min_m");
  if (e.uavs_min > e.uavs) c.fail("env.uavs_min", "must be <= env.uavs (0 = fixed swarm size)");
  if (e.topology_event_prob > 0.0f) {
    if (e.uavs < 2) c.fail("env.topology_event_prob", "needs env.uavs >= 2 (a loss or a join)");
    if (e.topology_event_step_min > e.topology_event_step_max)
      c.fail("env.topology_event_step_max", "must be >= topology_event_step_min");
    if (e.topology_event_step_max >= e.episode_steps)
      c.fail("env.topology_event_step_max", "must be < env.episode_steps");
  }
  return cfg;
}

namespace {
// Linear from `start` at env step `from` to `end` at `to`, constant outside (end < 0: start).
float linearLr(float start, float end, long long from, long long to, long long env_steps) {
  if (end < 0.0f || env_steps <= from) return start;
  if (env_steps >= to) return end;
  const double f = static_cast<double>(env_steps - from) / static_cast<double>(to - from);
  return static_cast<float>(static_cast<double>(start) + f * static_cast<double>(end - start));
}
}  // namespace

float actorLrAt(const AlgoConfig& a, long long env_steps) {
  return linearLr(a.actor_lr, a.actor_lr_end, a.warmup_actor_steps, a.actor_lr_anneal_steps,
                  env_steps);
}

float criticLrAt(const AlgoConfig& a, long long env_steps) {
  return linearLr(a.critic_lr, a.critic_lr_end, a.warmup_critic_steps, a.critic_lr_anneal_steps,
                  env_steps);
}

Algo parseAlgo(const std::string& name) {
  if (name == "maddpg") return Algo::kMaddpg;
  if (name == "per-maddpg") return Algo::kPerMaddpg;
  if (name == "maddpg-gat") return Algo::kMaddpgGat;
  if (name == "per-maddpg-gat") return Algo::kPerMaddpgGat;
  if (name == "td3") return Algo::kTd3;
  throw std::invalid_argument("unknown --algo '" + name +
                              "' (maddpg|per-maddpg|maddpg-gat|per-maddpg-gat|td3)");
}

const char* algoName(Algo a) {
  switch (a) {
    case Algo::kMaddpg:
      return "MADDPG";
    case Algo::kPerMaddpg:
      return "PER-MADDPG";
    case Algo::kMaddpgGat:
      return "MADDPG-GAT";
    case Algo::kPerMaddpgGat:
      return "PER-MADDPG-GAT";
    case Algo::kTd3:
      return "TD3";
  }
  return "?";
}

const char* algoFlag(Algo a) {
  switch (a) {
    case Algo::kMaddpg:
      return "maddpg";
    case Algo::kPerMaddpg:
      return "per-maddpg";
    case Algo::kMaddpgGat:
      return "maddpg-gat";
    case Algo::kPerMaddpgGat:
      return "per-maddpg-gat";
    case Algo::kTd3:
      return "td3";
  }
  return "?";
}

}  // namespace trainer
