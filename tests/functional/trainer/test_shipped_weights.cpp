// Closed loop: each shipped weight file (PER-MADDPG-GAT first), loaded through the flight core
// reader (CRC, validation, golden self-test) and run with the int8 actor exactly as onboard, flies
// 5 UAVs in the in-process Simbody sim from random starts to the pentagon (R = 0.3 m around
// (0, 0, 1)): E < 0.05 m after settling and no crash.
#include <flight/core/auction.hpp>
#include <flight/core/formation.hpp>
#include <flight/core/observation.hpp>
#include <flight/core/weight_file.hpp>
#include <sim/swarm.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#ifndef SWARM_SOURCE_DIR
#error "SWARM_SOURCE_DIR must point at the repository root"
#endif

namespace {

constexpr int kUavs = 5;
constexpr float kRadius_m = 0.3f;
constexpr int kSteps = 800;      // 8 s: settle within 5 s (training episode), hold 3 s
constexpr int kTailSteps = 100;  // E is averaged over the last 100 steps (metrics.json)

std::vector<std::uint8_t> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                   std::istreambuf_iterator<char>());
}

flight::UavState toCore(const sim::UavState& s) {
  flight::UavState o;
  for (std::size_t k = 0; k < 3; ++k) {
    o.pos_m[k] = static_cast<float>(s.pos_m[k]);
    o.vel_m_s[k] = static_cast<float>(s.vel_m_s[k]);
    o.omega_rad_s[k] = static_cast<float>(s.omega_rad_s[k]);
  }
  for (std::size_t k = 0; k < 4; ++k) o.att_q[k] = static_cast<float>(s.quat_wxyz[k]);
  return o;
}

struct FlightResult {
  double tail_swarm_error_m = 0.0;
  double tail_slot_error_m = 0.0;
  int crashes = 0;
};

// near_slots: every UAV starts at rest within +-0.1 m of its own slot (the from-scratch
// recipe's start distribution, configs/train/pentagon_scratch.yaml) instead of anywhere in
// the spawn box with an auction.
FlightResult fly(const flight::QuantisedActor& actor, std::uint64_t seed, bool near_slots) {
  sim::SimConfig cfg;
  cfg.groups = 1;
  cfg.uavs = kUavs;
  cfg.capacity = kUavs;
  cfg.spawn_half_width_m = 1.0;  // the training spawn box (configs/train/pentagon_*.yaml)
  sim::Swarm swarm;
  swarm.reset(seed, cfg);
  const flight::Vec3f centre{0.0f, 0.0f, 1.0f};
  flight::FormationSpec spec;
  spec.size_m = kRadius_m;
  flight::SlotArray slots{};
  EXPECT_EQ(flight::formationSlots(spec, kUavs, centre, &slots), flight::Status::kOk);
  std::array<flight::Vec3f, kUavs> pos{};
  for (int i = 0; i < kUavs; ++i)
    pos[static_cast<std::size_t>(i)] =
        toCore(swarm.result().states[static_cast<std::size_t>(i)]).pos_m;
  std::vector<flight::AuctionAgent> agents(kUavs);
  flight::AuctionResult assignment;
  if (near_slots) {
    std::uniform_real_distribution<double> off(-0.1, 0.1);
    std::mt19937_64 rng(seed);
    for (int i = 0; i < kUavs; ++i) {
      const auto& sl = slots[static_cast<std::size_t>(i)];
      swarm.setUavState(0, i, {sl[0] + off(rng), sl[1] + off(rng), sl[2] + off(rng)}, {},
                        {1.0, 0.0, 0.0, 0.0}, {});
      assignment.slot_of[static_cast<std::size_t>(i)] = i;
    }
  } else {
    EXPECT_EQ(flight::runAuction(pos.data(), kUavs, slots.data(), flight::AuctionConfig{},
                                 agents.data(), &assignment),
              flight::Status::kOk);
  }
  std::array<flight::Action, kUavs> prev{};
  std::vector<sim::Action> cmd(kUavs);
  FlightResult r;
  for (int t = 0; t < kSteps; ++t) {
    const auto& st = swarm.result().states;
    std::array<flight::NeighbourState, kUavs> nb{};
    std::array<flight::UavState, kUavs> core{};
    for (int i = 0; i < kUavs; ++i) {
      core[static_cast<std::size_t>(i)] = toCore(st[static_cast<std::size_t>(i)]);
      nb[static_cast<std::size_t>(i)].id = st[static_cast<std::size_t>(i)].alive ? i : -1;
      nb[static_cast<std::size_t>(i)].pos_m = core[static_cast<std::size_t>(i)].pos_m;
      nb[static_cast<std::size_t>(i)].vel_m_s = core[static_cast<std::size_t>(i)].vel_m_s;
    }
    for (int i = 0; i < kUavs; ++i) {
      flight::Observation obs;
      const auto slot =
          slots[static_cast<std::size_t>(assignment.slot_of[static_cast<std::size_t>(i)])];
      flight::Action u{};
      if (flight::buildObservation(i, core[static_cast<std::size_t>(i)], nb.data(), kUavs, slot,
                                   prev[static_cast<std::size_t>(i)], actor.obs_config,
                                   &obs) == flight::Status::kOk) {
        EXPECT_EQ(flight::actorForwardInt8(actor, obs, &u), flight::Status::kOk);
      }
      prev[static_cast<std::size_t>(i)] = u;
      cmd[static_cast<std::size_t>(i)] = u;
    }
    const sim::StepResult& res = swarm.step(cmd);
    for (const auto& ev : res.events) {
      if (ev.kind != sim::EventKind::kRemoved && ev.kind != sim::EventKind::kAdded) ++r.crashes;
    }
    if (t >= kSteps - kTailSteps) {
      std::array<flight::Vec3f, kUavs> p{};
      double slot_err = 0.0;
      for (int i = 0; i < kUavs; ++i) {
        p[static_cast<std::size_t>(i)] = toCore(res.states[static_cast<std::size_t>(i)]).pos_m;
        const auto slot =
            slots[static_cast<std::size_t>(assignment.slot_of[static_cast<std::size_t>(i)])];
        double d2 = 0.0;
        for (std::size_t k = 0; k < 3; ++k)
          d2 += static_cast<double>((p[static_cast<std::size_t>(i)][k] - slot[k]) *
                                    (p[static_cast<std::size_t>(i)][k] - slot[k]));
        slot_err += std::sqrt(d2) / kUavs;
      }
      r.tail_swarm_error_m +=
          static_cast<double>(flight::swarmError(p.data(), kUavs, kRadius_m)) / kTailSteps;
      r.tail_slot_error_m += slot_err / kTailSteps;
    }
  }
  return r;
}

struct Shipped {
  const char* algo;  // the directory under configs/weights/
  flight::ActorVariant variant;
  bool near_slots = false;
};

class ShippedWeights : public ::testing::TestWithParam<Shipped> {};

std::string paramName(const ::testing::TestParamInfo<Shipped>& i) {
  std::string n = i.param.algo;
  for (char& c : n)
    if (c == '-' || c == '/') c = '_';
  return n;
}

TEST_P(ShippedWeights, FormAndHoldThePentagon) {
  const Shipped sw = GetParam();
  const auto bytes =
      readAll(std::string(SWARM_SOURCE_DIR) + "/configs/weights/" + sw.algo + "/actor.qw");
  ASSERT_FALSE(bytes.empty()) << "configs/weights/" << sw.algo << "/actor.qw missing";
  flight::QuantisedActor actor;
  flight::WeightFileInfo info;
  ASSERT_EQ(flight::loadWeightFile(bytes.data(), bytes.size(), &actor, &info), flight::Status::kOk);
  EXPECT_EQ(actor.desc.variant, sw.variant);
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const FlightResult r = fly(actor, seed, sw.near_slots);
    std::printf("%s seed %u: E %.4f m, slot error %.4f m, crashes %d\n", sw.algo,
                static_cast<unsigned>(seed), r.tail_swarm_error_m, r.tail_slot_error_m, r.crashes);
    EXPECT_EQ(r.crashes, 0) << "seed " << seed;
    EXPECT_LT(r.tail_swarm_error_m, flight::kSettleThreshold_m) << "seed " << seed;
    EXPECT_LT(r.tail_slot_error_m, 0.10) << "seed " << seed;
  }
}

// PER-MADDPG-GAT is the product; the baselines are shipped for comparison and must fly too.
INSTANTIATE_TEST_SUITE_P(Algorithms, ShippedWeights,
                         ::testing::Values(Shipped{"per-maddpg-gat", flight::ActorVariant::kGat},
                                           Shipped{"maddpg-gat", flight::ActorVariant::kGat},
                                           Shipped{"per-maddpg", flight::ActorVariant::kMlp},
                                           Shipped{"maddpg", flight::ActorVariant::kMlp},
                                           Shipped{"per-maddpg-gat-varying-n",
                                                   flight::ActorVariant::kGat}),
                         paramName);

// The from-scratch actors (configs/weights/scratch/) learnt the pentagon from
// starts near the slots, and are held to that: from the random spawn box they are not safe
// (trainer/README.md section 6).
INSTANTIATE_TEST_SUITE_P(
    Scratch, ShippedWeights,
    ::testing::Values(Shipped{"scratch/per-maddpg-gat", flight::ActorVariant::kGat, true},
                      Shipped{"scratch/maddpg-gat", flight::ActorVariant::kGat, true},
                      Shipped{"scratch/per-maddpg", flight::ActorVariant::kMlp, true},
                      Shipped{"scratch/maddpg", flight::ActorVariant::kMlp, true}),
    paramName);

}  // namespace
