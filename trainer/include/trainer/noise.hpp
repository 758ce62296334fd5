#pragma once
// Exploration noise added to the actor's action during data collection: Gaussian or
// Ornstein-Uhlenbeck, with sigma annealed linearly from sigma_start to sigma_end.
#include <trainer/params.hpp>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

namespace trainer {

enum class NoiseKind { kGaussian, kOu };

struct NoiseConfig {
  NoiseKind kind = NoiseKind::kGaussian;
  float sigma_start = 0.3f;
  float sigma_end = 0.05f;
  long long anneal_steps = 200000;  // env steps over which sigma goes start -> end
  float ou_theta = 0.15f;           // OU mean reversion per step
};

class ExplorationNoise {
 public:
  ExplorationNoise() = default;
  ExplorationNoise(const NoiseConfig& cfg, int channels) : cfg_(cfg), state_(channels, 0.0f) {}

  float sigma(long long env_step) const {
    const double f =
        cfg_.anneal_steps > 0
            ? std::min(1.0, static_cast<double>(env_step) / static_cast<double>(cfg_.anneal_steps))
            : 1.0;
    return static_cast<float>(static_cast<double>(cfg_.sigma_start) +
                              f * static_cast<double>(cfg_.sigma_end - cfg_.sigma_start));
  }
  /// Noise for channel c (agent * act_dim + k) at this env step.
  float sample(int c, long long env_step, Rng& rng) {
    const float s = sigma(env_step);
    const float g = normal_(rng);
    if (cfg_.kind == NoiseKind::kGaussian) return s * g;
    // AR(1) form of OU with unit stationary variance: x += -theta x + sqrt(theta (2 - theta)) g
    float& x = state_[static_cast<std::size_t>(c)];
    x += -cfg_.ou_theta * x + std::sqrt(cfg_.ou_theta * (2.0f - cfg_.ou_theta)) * g;
    return s * x;
  }
  /// Resets the OU state of channels [first, first + count) (episode start).
  void resetChannels(int first, int count) {
    for (int i = first; i < first + count && i < static_cast<int>(state_.size()); ++i)
      state_[static_cast<std::size_t>(i)] = 0.0f;
  }

 private:
  NoiseConfig cfg_;
  std::vector<float> state_;
  std::normal_distribution<float> normal_{0.0f, 1.0f};
};

}  // namespace trainer
