#include <trainer/replay.hpp>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace trainer {

ReplayBuffer::ReplayBuffer(const ReplayConfig& cfg) : cfg_(cfg) {
  if (cfg.agents < 1 || cfg.agents > 255 || cfg.capacity_steps == 0) {
    throw std::invalid_argument("replay: agents must be 1..255 and capacity > 0");
  }
  const std::size_t rows = cfg.capacity_steps;
  const std::size_t n = static_cast<std::size_t>(cfg.agents);
  obs_.assign(rows * n * static_cast<std::size_t>(cfg.obs_dim), 0.0f);
  next_obs_.assign(obs_.size(), 0.0f);
  act_.assign(rows * n * static_cast<std::size_t>(cfg.act_dim), 0.0f);
  rew_.assign(rows * n, 0.0f);
  term_.assign(rows, 0);
  ord_.assign(rows * n * n, 0);
  next_ord_.assign(rows * n * n, 0);
  live_.assign(rows * n, 0);
  if (cfg.store_reward_terms)
    terms_.assign(rows * n * static_cast<std::size_t>(kRewardTerms), 0.0f);
  if (cfg.prioritized) tree_.resize(rows * n);
}

void ReplayBuffer::add(const float* obs, const float* act, const float* rew, const float* next_obs,
                       bool terminal, const std::uint8_t* order, const std::uint8_t* next_order,
                       const std::uint8_t* live, const float* reward_terms) {
  const std::size_t row = next_;
  if (cfg_.store_reward_terms != (reward_terms != nullptr)) {
    throw std::invalid_argument(
        "replay: reward terms given to a buffer that does not store them, or missing");
  }
  const std::size_t n = static_cast<std::size_t>(cfg_.agents);
  if (live != nullptr && live[0] == 0)
    throw std::invalid_argument("replay: agent 0 of a row must be present");
  if (size_ == cfg_.capacity_steps) {  // overwriting the oldest row
    for (std::size_t a = 0; a < n; ++a) live_transitions_ -= live_[row * n + a];
  }
  for (std::size_t a = 0; a < n; ++a) {
    live_[row * n + a] = (live == nullptr || live[a] != 0) ? 1 : 0;
    live_transitions_ += live_[row * n + a];
  }
  std::copy(obs, obs + n * static_cast<std::size_t>(cfg_.obs_dim),
            &obs_[idx(row, 0, cfg_.obs_dim)]);
  std::copy(next_obs, next_obs + n * static_cast<std::size_t>(cfg_.obs_dim),
            &next_obs_[idx(row, 0, cfg_.obs_dim)]);
  std::copy(act, act + n * static_cast<std::size_t>(cfg_.act_dim),
            &act_[idx(row, 0, cfg_.act_dim)]);
  std::copy(rew, rew + n, &rew_[row * n]);
  if (reward_terms != nullptr) {
    std::copy(reward_terms, reward_terms + n * static_cast<std::size_t>(kRewardTerms),
              &terms_[idx(row, 0, kRewardTerms)]);
  }
  term_[row] = terminal ? 1 : 0;
  std::copy(order, order + n * n, &ord_[idx(row, 0, cfg_.agents)]);
  std::copy(next_order, next_order + n * n, &next_ord_[idx(row, 0, cfg_.agents)]);
  if (cfg_.prioritized) {
    // New transitions get the current maximum priority so each is replayed at least once soon.
    // Absent agents get priority 0: never sampled.
    for (std::size_t a = 0; a < n; ++a)
      tree_.set(row * n + a, live_[row * n + a] ? max_priority_ : 0.0);
  }
  next_ = (next_ + 1) % cfg_.capacity_steps;
  size_ = std::min(size_ + 1, cfg_.capacity_steps);
}

void ReplayBuffer::append(const ReplayBuffer& src) {
  if (src.cfg_.agents != cfg_.agents || src.cfg_.obs_dim != cfg_.obs_dim ||
      src.cfg_.act_dim != cfg_.act_dim || src.cfg_.store_reward_terms != cfg_.store_reward_terms) {
    throw std::invalid_argument("replay: append from a buffer with another row layout");
  }
  const std::size_t first = src.size_ < src.cfg_.capacity_steps ? 0 : src.next_;
  for (std::size_t k = 0; k < src.size_; ++k) {
    const std::size_t r = (first + k) % src.cfg_.capacity_steps;
    add(&src.obs_[src.idx(r, 0, cfg_.obs_dim)], &src.act_[src.idx(r, 0, cfg_.act_dim)],
        &src.rew_[r * static_cast<std::size_t>(cfg_.agents)],
        &src.next_obs_[src.idx(r, 0, cfg_.obs_dim)], src.term_[r] != 0,
        &src.ord_[src.idx(r, 0, cfg_.agents)], &src.next_ord_[src.idx(r, 0, cfg_.agents)],
        &src.live_[r * static_cast<std::size_t>(cfg_.agents)],
        cfg_.store_reward_terms ? &src.terms_[src.idx(r, 0, kRewardTerms)] : nullptr);
  }
}

void ReplayBuffer::clear() {
  size_ = 0;
  next_ = 0;
  live_transitions_ = 0;
  max_priority_ = 1.0;
  if (cfg_.prioritized) {
    tree_ = SumTree();
    tree_.resize(cfg_.capacity_steps * static_cast<std::size_t>(cfg_.agents));
  }
}

void ReplayBuffer::relabel(const RewardConfig& c) {
  if (!cfg_.store_reward_terms)
    throw std::logic_error("replay: relabel without stored reward terms");
  const std::size_t n = static_cast<std::size_t>(cfg_.agents);
  for (std::size_t row = 0; row < size_; ++row) {
    for (std::size_t a = 0; a < n; ++a) {
      if (!live_[row * n + a]) continue;
      RewardTerms t;
      std::copy_n(&terms_[idx(row, static_cast<int>(a), kRewardTerms)], kRewardTerms, t.begin());
      rew_[row * n + a] = combineReward(c, t);
    }
  }
}

double ReplayBuffer::beta(long long update_step) const {
  const double f =
      cfg_.beta_steps > 0
          ? std::min(1.0, static_cast<double>(update_step) / static_cast<double>(cfg_.beta_steps))
          : 1.0;
  return static_cast<double>(cfg_.beta_start) +
         f * static_cast<double>(cfg_.beta_end - cfg_.beta_start);
}

double ReplayBuffer::probability(std::size_t row, int agent) const {
  const std::size_t leaf =
      row * static_cast<std::size_t>(cfg_.agents) + static_cast<std::size_t>(agent);
  if (!cfg_.prioritized) return live_[leaf] ? 1.0 / static_cast<double>(live_transitions_) : 0.0;
  return tree_.get(leaf) / tree_.total();
}

void ReplayBuffer::sample(int batch, long long update_step, Rng& rng,
                          std::vector<ReplaySample>& out) const {
  if (size_ == 0) throw std::logic_error("replay: sample from an empty buffer");
  out.resize(static_cast<std::size_t>(batch));
  const std::size_t n = static_cast<std::size_t>(cfg_.agents);
  const std::size_t count = transitions();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  if (!cfg_.prioritized) {
    std::uniform_int_distribution<std::size_t> pick(0, count - 1);
    for (auto& s : out) {
      std::size_t leaf = pick(rng);
      while (live_[leaf] == 0) leaf = pick(rng);  // agent 0 of every row is present
      s.row = leaf / n;
      s.agent = static_cast<int>(leaf % n);
      s.weight = 1.0f;
    }
    return;
  }
  const double total = tree_.total();
  const double segment = total / batch;
  const double b = beta(update_step);
  float max_w = 0.0f;
  for (int j = 0; j < batch; ++j) {
    const double mass = std::min((j + u01(rng)) * segment, std::nextafter(total, 0.0));
    std::size_t leaf = tree_.find(mass);
    if (leaf >= count) leaf = count - 1;
    while (leaf > 0 && live_[leaf] == 0) --leaf;  // round-off at an absent agent's edge
    ReplaySample& s = out[static_cast<std::size_t>(j)];
    s.row = leaf / n;
    s.agent = static_cast<int>(leaf % n);
    const double p = tree_.get(leaf) / total;
    s.weight = static_cast<float>(std::pow(static_cast<double>(live_transitions_) * p, -b));
    max_w = std::max(max_w, s.weight);
  }
  for (auto& s : out) s.weight /= max_w;
}

void ReplayBuffer::updatePriorities(const std::vector<ReplaySample>& samples, const float* td_abs) {
  if (!cfg_.prioritized) return;
  const std::size_t n = static_cast<std::size_t>(cfg_.agents);
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const double p =
        std::pow(static_cast<double>(std::fabs(td_abs[j])) + static_cast<double>(cfg_.eps),
                 static_cast<double>(cfg_.alpha));
    const std::size_t leaf = samples[j].row * n + static_cast<std::size_t>(samples[j].agent);
    if (live_[leaf] == 0) continue;  // (sample() never returns one; keep absent agents at 0)
    tree_.set(leaf, p);
    max_priority_ = std::max(max_priority_, p);
  }
}

namespace {
template <typename T>
void writeRows(std::ostream& os, const std::vector<T>& v, std::size_t count) {
  const std::uint64_t n = count;
  os.write(reinterpret_cast<const char*>(&n), sizeof n);
  os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <typename T>
void readRows(std::istream& is, std::vector<T>& v) {
  std::uint64_t n = 0;
  is.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!is || n > v.size()) throw std::runtime_error("replay checkpoint does not match the config");
  is.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!is) throw std::runtime_error("replay checkpoint is truncated");
}
}  // namespace

void ReplayBuffer::save(std::ostream& os) const {
  const std::uint64_t hdr[3] = {size_, next_, cfg_.capacity_steps};
  os.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
  os.write(reinterpret_cast<const char*>(&max_priority_), sizeof max_priority_);
  // Rows [0, size_) are the filled ones (the ring fills from 0), so only those are written.
  const std::size_t n = static_cast<std::size_t>(cfg_.agents);
  writeRows(os, obs_, size_ * n * static_cast<std::size_t>(cfg_.obs_dim));
  writeRows(os, next_obs_, size_ * n * static_cast<std::size_t>(cfg_.obs_dim));
  writeRows(os, act_, size_ * n * static_cast<std::size_t>(cfg_.act_dim));
  writeRows(os, rew_, size_ * n);
  if (cfg_.store_reward_terms)
    writeRows(os, terms_, size_ * n * static_cast<std::size_t>(kRewardTerms));
  writeRows(os, term_, size_);
  writeRows(os, ord_, size_ * n * n);
  writeRows(os, next_ord_, size_ * n * n);
  writeRows(os, live_, size_ * n);
  writeRows(os, tree_.raw(), tree_.raw().size());
}

void ReplayBuffer::load(std::istream& is) {
  std::uint64_t hdr[3] = {0, 0, 0};
  is.read(reinterpret_cast<char*>(hdr), sizeof hdr);
  if (!is || hdr[2] != cfg_.capacity_steps || hdr[0] > cfg_.capacity_steps) {
    throw std::runtime_error("replay checkpoint does not match the config");
  }
  is.read(reinterpret_cast<char*>(&max_priority_), sizeof max_priority_);
  size_ = hdr[0];
  next_ = hdr[1];
  readRows(is, obs_);
  readRows(is, next_obs_);
  readRows(is, act_);
  readRows(is, rew_);
  if (cfg_.store_reward_terms) readRows(is, terms_);
  readRows(is, term_);
  readRows(is, ord_);
  readRows(is, next_ord_);
  readRows(is, live_);
  live_transitions_ = 0;
  for (std::size_t i = 0; i < size_ * static_cast<std::size_t>(cfg_.agents); ++i)
    live_transitions_ += live_[i];
  std::vector<double> raw = tree_.raw();
  readRows(is, raw);
  tree_.setRaw(raw);
}

}  // namespace trainer
