// NodeLogic without DDS: several nodes exchange their bids directly, as the bus would
// deliver them (every node hears every bid, own included).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "flight/core/frames.hpp"
#include "flight/core/weight_file.hpp"
#include "flight_node/mission_codec.hpp"
#include "flight_node/node_logic.hpp"

namespace {

namespace msg = swarm_msgs::msg;
using flight_node::NodeConfig;
using flight_node::NodeLogic;

msg::UavState state(int id, uint32_t step, double x, double y, double z,
                    uint8_t status = msg::UAV_ALIVE) {
  msg::UavState s;
  s.id(static_cast<uint16_t>(id));
  s.step(step);
  s.time_s(step * flight::kControlDt_s);
  s.pos_m({x, y, z});
  s.vel_m_s({0, 0, 0});
  s.quat_wxyz({1, 0, 0, 0});
  s.omega_rad_s({0, 0, 0});
  s.status(status);
  return s;
}

msg::FormationCommand mission(uint32_t seq, double radius = 0.3) {
  msg::FormationCommand m;
  m.seq(seq);
  m.target_m({0.0, 0.0, 1.0});
  m.shape(msg::SHAPE_POLYGON);
  m.radius_m(radius);
  return m;
}

class Swarm {
 public:
  explicit Swarm(int n, const flight::TransitConfig& transit = {})
      : nodes_(static_cast<size_t>(n)), pos_(static_cast<size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      NodeConfig c;
      c.id = i;
      c.mode = flight::ControllerMode::kPid;
      c.transit = transit;
      EXPECT_EQ(nodes_[i].init(c, nullptr, 0), flight::Status::kOk);
      const double a = 2.0 * M_PI * i / n + 0.4;
      pos_[i] = {1.2 * std::cos(a), 1.2 * std::sin(a), 1.0};
      alive_.push_back(true);
      status_.push_back(msg::UAV_ALIVE);
    }
    for (auto& node : nodes_) node.onMission(mission(1));
  }
  // One control step: every live node hears every live state, then bids flow until quiet.
  void step() {
    ++step_;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (!alive_[i]) continue;
      for (size_t j = 0; j < nodes_.size(); ++j) {
        if (!alive_[j] || i == j) continue;
        nodes_[i].onState(
            state(static_cast<int>(j), step_, pos_[j][0], pos_[j][1], pos_[j][2], status_.at(j)));
      }
      nodes_[i].onState(
          state(static_cast<int>(i), step_, pos_[i][0], pos_[i][1], pos_[i][2], status_.at(i)));
      EXPECT_TRUE(nodes_[i].takeCommand().has_value());
    }
    flush();
  }
  void flush() {
    for (int guard = 0; guard < 100000; ++guard) {
      std::vector<msg::AuctionBid> bus;
      for (size_t i = 0; i < nodes_.size(); ++i)
        if (alive_[i])
          for (auto& b : nodes_[i].takeBids()) bus.push_back(b);
      if (bus.empty()) return;
      for (const auto& b : bus)
        for (size_t i = 0; i < nodes_.size(); ++i)
          if (alive_[i]) nodes_[i].onBid(b);
    }
    FAIL() << "bids never stopped";
  }
  std::vector<NodeLogic> nodes_;
  std::vector<std::array<double, 3>> pos_;
  std::vector<bool> alive_;
  std::vector<uint8_t> status_;  // what the simulator says of each UAV (alive_: it talks)
  uint32_t step_ = 0;
};

void expectPermutation(const Swarm& s, int n_live) {
  std::set<int> slots;
  for (size_t i = 0; i < s.nodes_.size(); ++i) {
    if (!s.alive_[i]) continue;
    ASSERT_TRUE(s.nodes_[i].auctionConverged()) << "node " << i;
    slots.insert(s.nodes_[i].assignedSlot());
  }
  EXPECT_EQ(static_cast<int>(slots.size()), n_live);
  EXPECT_EQ(*slots.begin(), 0);
  EXPECT_EQ(*slots.rbegin(), n_live - 1);
}

TEST(NodeLogic, FiveNodesAgreeOnAPermutationOfFiveSlots) {
  Swarm s(5);
  for (int k = 0; k < 3; ++k) s.step();
  expectPermutation(s, 5);
  for (const auto& n : s.nodes_) EXPECT_EQ(n.liveMask(), 0b11111u);
}

// A waypoint change mid-transit re-plans. With the entry bump (the default) every node's
// reference moves on at the old plan's mean velocity, the same for all (so the bump is a
// common translation), and each position is continuous; with it off (entry_decel 0) the
// references stop dead at the points they had reached.
class EntryBump : public ::testing::TestWithParam<float> {};

TEST_P(EntryBump, WaypointChangeMidTransit) {
  const float decel = GetParam();
  flight::TransitConfig transit;
  transit.entry_decel_m_s2 = decel;
  Swarm s(3, transit);
  msg::FormationCommand first = mission(2);  // off-centre, so the references move together
  first.target_m({0.8, 0.0, 1.0});
  for (auto& node : s.nodes_) node.onMission(first);
  for (int k = 0; k < 60; ++k) s.step();
  std::array<flight::TransitReference, 3> before{};
  flight::Vec3f mean{};
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(s.nodes_[static_cast<size_t>(i)].transitPlan().valid);
    before[static_cast<size_t>(i)] = s.nodes_[static_cast<size_t>(i)].referenceAt(s.step_);
    for (int a = 0; a < 3; ++a) mean[a] += before[static_cast<size_t>(i)].vel_m_s[a] / 3.0f;
  }
  const float v_mean = std::sqrt(flight::squaredDistance(mean, {}));
  ASSERT_GT(v_mean, 0.05f) << "the references do not move together";
  ASSERT_GT(std::sqrt(flight::squaredDistance(before[0].vel_m_s, mean)), 0.05f)
      << "node 0 moves like the mean: the test would not tell common from own";
  msg::FormationCommand next = mission(3);
  next.target_m({0.8, 0.8, 1.0});
  for (auto& node : s.nodes_) node.onMission(next);
  s.step();
  for (int i = 0; i < 3; ++i) {
    const flight::TransitReference r = s.nodes_[static_cast<size_t>(i)].referenceAt(s.step_);
    const flight::TransitReference& b = before[static_cast<size_t>(i)];
    flight::Vec3f coast = b.pos_m;  // the old reference one step on
    for (int a = 0; a < 3; ++a) coast[a] += b.vel_m_s[a] * static_cast<float>(flight::kControlDt_s);
    EXPECT_LT(std::sqrt(flight::squaredDistance(r.pos_m, coast)), 0.011f) << "node " << i;
    if (decel > 0.0f) {
      EXPECT_LT(std::sqrt(flight::squaredDistance(r.vel_m_s, mean)), 0.05f) << "node " << i;
    } else {
      EXPECT_LT(std::sqrt(flight::squaredDistance(r.vel_m_s, {})), 0.05f) << "node " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Decel, EntryBump, ::testing::Values(2.0f, 0.0f));

TEST(NodeLogic, SilentPeerIsFailedAfterItsDeadlineAndTheRestReauction) {
  Swarm s(5);
  for (int k = 0; k < 3; ++k) s.step();
  const uint32_t epoch_before = s.nodes_[0].epoch();
  s.alive_[3] = false;  // node 3 stops talking (killed): no status message at all
  const uint32_t fail_after = NodeConfig{}.fail_after_steps;
  for (uint32_t k = 0; k < fail_after; ++k) s.step();
  EXPECT_EQ(s.nodes_[0].liveMask(), 0b11111u) << "failed before its deadline";
  s.step();
  s.step();
  expectPermutation(s, 4);
  for (size_t i = 0; i < 5; ++i)
    if (s.alive_[i]) {
      EXPECT_EQ(s.nodes_[i].liveMask(), 0b10111u);
      EXPECT_GT(s.nodes_[i].epoch(), epoch_before);
    }
}

TEST(NodeLogic, NewIdJoinsAndSixSlotsAreAuctioned) {
  Swarm s(5);
  for (int k = 0; k < 3; ++k) s.step();
  s.nodes_.emplace_back();
  NodeConfig c;
  c.id = 5;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(s.nodes_.back().init(c, nullptr, 0), flight::Status::kOk);
  s.nodes_.back().onMission(mission(1));
  s.pos_.push_back({-1.0, 1.0, 1.0});
  s.alive_.push_back(true);
  s.status_.push_back(msg::UAV_ALIVE);
  s.step();
  s.step();
  expectPermutation(s, 6);
}

TEST(NodeLogic, HostileStatesAreRejectedAndCounted) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(n.init(c, nullptr, 0), flight::Status::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(n.onState(state(0, 1, nan, 0, 1)));
  EXPECT_FALSE(n.onState(state(0, 1, 0, inf, 1)));
  EXPECT_FALSE(n.onState(state(0, 1, 1e9, 0, 1)));
  EXPECT_FALSE(n.onState(state(64, 1, 0, 0, 1)));    // id beyond capacity
  EXPECT_FALSE(n.onState(state(1, 1, 0, 0, 1, 9)));  // unknown status
  auto bad_q = state(0, 1, 0, 0, 1);
  bad_q.quat_wxyz({0, 0, 0, 0});
  EXPECT_FALSE(n.onState(bad_q));
  auto fast = state(1, 1, 0, 0, 1);
  fast.vel_m_s({1e4, 0, 0});
  EXPECT_FALSE(n.onState(fast));
  EXPECT_EQ(n.counters().rejected_states, 7u);
  EXPECT_FALSE(n.takeCommand().has_value()) << "a rejected state produced a command";

  EXPECT_TRUE(n.onState(state(0, 5, 0, 0, 1)));
  const auto first = n.takeCommand();
  ASSERT_TRUE(first.has_value());
  EXPECT_TRUE(n.onState(state(0, 5, 0, 0, 1)));  // re-published step: the same answer again
  const auto again = n.takeCommand();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->step(), 5u);
  EXPECT_EQ(again->u(), first->u());
  EXPECT_EQ(n.counters().commands, 1u) << "a re-sent answer is not a new control step";
  EXPECT_TRUE(n.onState(state(0, 4, 0, 0, 1)));  // stale step
  EXPECT_FALSE(n.takeCommand().has_value());
  EXPECT_EQ(n.counters().stale_states, 2u);
}

TEST(NodeLogic, HostileBidsAndMissionsAreRejected) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(n.init(c, nullptr, 0), flight::Status::kOk);
  msg::AuctionBid b;
  b.bidder(2);
  b.epoch(1);
  b.live_mask(0b111);
  b.slot(1);
  b.price(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(n.onBid(b));
  b.price(1e30);
  EXPECT_FALSE(n.onBid(b));
  b.price(0.1);
  b.bidder(7);  // not in its own live mask
  EXPECT_FALSE(n.onBid(b));
  b.bidder(200);
  EXPECT_FALSE(n.onBid(b));
  EXPECT_EQ(n.counters().rejected_bids, 4u);

  auto m = mission(1);
  m.target_m({std::numeric_limits<double>::infinity(), 0, 1});
  EXPECT_FALSE(n.onMission(m));
  m = mission(1, -0.3);
  EXPECT_FALSE(n.onMission(m));
  m = mission(1);
  m.shape(42);
  EXPECT_FALSE(n.onMission(m));
  EXPECT_EQ(n.counters().rejected_missions, 3u);
  EXPECT_TRUE(n.onMission(mission(1)));
}

// A simulator restarted early (its step counter back at 0 before it ever reached the
// restart gap) is recognised by its new writer and answered from its first state; the same
// states from an unknown source are indistinguishable from stale ones and stay unanswered.
TEST(NodeLogic, SimulatorRestartIsRecognisedByItsNewWriter) {
  for (const bool with_source : {true, false}) {
    NodeLogic node;
    NodeConfig c;
    c.id = 0;
    c.mode = flight::ControllerMode::kPid;
    ASSERT_EQ(node.init(c, nullptr, 0), flight::Status::kOk);
    node.onMission(mission(1));
    const uint64_t old_sim = with_source ? 0xA11CE : 0, new_sim = with_source ? 0xB0B : 0;
    for (uint32_t k = 0; k <= 40; ++k) {
      ASSERT_TRUE(node.onState(state(0, k, 0.5, 0.0, 1.0), old_sim));
      ASSERT_TRUE(node.takeCommand().has_value()) << "step " << k;
      node.takeBids();
    }
    // The restarted simulator: step 0 again, a new spawn position.
    ASSERT_TRUE(node.onState(state(0, 0, -0.4, 0.2, 0.8), new_sim));
    const auto cmd = node.takeCommand();
    EXPECT_EQ(cmd.has_value(), with_source);
    if (cmd) {
      EXPECT_EQ(cmd->step(), 0u);
    }
    EXPECT_EQ(node.counters().sim_restarts, with_source ? 1u : 0u);
    // From then on the new run is followed step by step.
    if (with_source) {
      node.takeBids();
      ASSERT_TRUE(node.onState(state(0, 1, -0.4, 0.2, 0.8), new_sim));
      const auto next = node.takeCommand();
      ASSERT_TRUE(next.has_value());
      EXPECT_EQ(next->step(), 1u);
      EXPECT_EQ(node.counters().sim_restarts, 1u);
    }
  }
}

// swarm_sim failed UAV 3 for silence (a cut link) and publishes UAV_FAILED for it; its node
// hears that once the link is back, answers with hover to be re-admitted, and after the
// re-admission (ALIVE again) comes back like a joining UAV: five slots again.
TEST(NodeLogic, FailedBySimulatorAnswersWithHoverAndRejoinsWhenReadmitted) {
  Swarm s(5);
  for (int k = 0; k < 3; ++k) s.step();
  expectPermutation(s, 5);
  const uint32_t epoch_before = s.nodes_[0].epoch();
  s.status_[3] = msg::UAV_FAILED;
  for (int k = 0; k < 3; ++k) {
    ++s.step_;
    for (size_t i = 0; i < 5; ++i) {
      for (size_t j = 0; j < 5; ++j)
        if (j != i)
          s.nodes_[i].onState(state(static_cast<int>(j), s.step_, s.pos_[j][0], s.pos_[j][1],
                                    s.pos_[j][2], s.status_[j]));
      ASSERT_TRUE(s.nodes_[i].onState(state(static_cast<int>(i), s.step_, s.pos_[i][0],
                                            s.pos_[i][1], s.pos_[i][2], s.status_[i])));
      const auto cmd = s.nodes_[i].takeCommand();
      ASSERT_TRUE(cmd.has_value()) << "node " << i << " answers its state";
      if (i == 3) {
        EXPECT_EQ(cmd->step(), s.step_);
        for (float u : cmd->u()) EXPECT_EQ(u, 0.0f) << "hover while out of the physics";
        EXPECT_EQ(cmd->slot(), -1);
        EXPECT_EQ(cmd->source(), msg::CMD_PID);
      }
    }
    s.flush();
  }
  const NodeLogic& failed = s.nodes_[3];
  EXPECT_TRUE(failed.ownAlive()) << "UAV_FAILED is not final, unlike UAV_REMOVED";
  EXPECT_TRUE(failed.failedBySim());
  EXPECT_EQ(failed.assignedSlot(), -1) << "its slot went to the re-auction";
  EXPECT_EQ(failed.counters().sim_failures, 1u);
  std::set<int> slots;
  for (size_t i : {0u, 1u, 2u, 4u}) {
    EXPECT_EQ(s.nodes_[i].liveMask(), 0b10111u) << "peers count a UAV_FAILED UAV as failed";
    EXPECT_GT(s.nodes_[i].epoch(), epoch_before);
    ASSERT_TRUE(s.nodes_[i].auctionConverged());
    slots.insert(s.nodes_[i].assignedSlot());
  }
  EXPECT_EQ(slots, (std::set<int>{0, 1, 2, 3}));

  s.status_[3] = msg::UAV_ALIVE;  // re-admitted
  s.step();
  s.step();
  expectPermutation(s, 5);
  EXPECT_FALSE(failed.failedBySim());
  EXPECT_EQ(failed.counters().readmissions, 1u);
  for (const auto& n : s.nodes_) EXPECT_EQ(n.liveMask(), 0b11111u);
}

TEST(NodeLogic, OwnRemovalStopsTheNode) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(n.init(c, nullptr, 0), flight::Status::kOk);
  n.onState(state(0, 1, 0, 0, 1));
  EXPECT_TRUE(n.ownAlive());
  n.onState(state(0, 2, 0, 0, 1, msg::UAV_REMOVED));
  EXPECT_FALSE(n.ownAlive());
}

TEST(NodeLogic, ActorModeRefusesMissingOrCorruptWeights) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kActor;
  EXPECT_NE(n.init(c, nullptr, 0), flight::Status::kOk);
  std::vector<uint8_t> junk(512, 0xAB);
  EXPECT_NE(n.init(c, junk.data(), junk.size()), flight::Status::kOk);
}

// An actor with an action-history input: the node's core records every command
// it sends, newest first, and a simulator restart starts the history from zero.
std::vector<uint8_t> historyActorFile(uint32_t h) {
  flight::WeightFileSource src;
  src.desc.variant = flight::ActorVariant::kMlp;
  src.desc.neighbour_dim = flight::kNeighbourDim;
  src.desc.key_dim = 0;
  src.desc.attn_dim = 0;
  src.desc.hidden1 = 16;
  src.desc.hidden2 = 16;
  src.desc.action_history = h;
  src.desc.hidden_activation = flight::HiddenActivation::kTanh;
  std::vector<std::vector<float>> store(flight::kTensorCount);
  uint32_t x = 12345;
  for (int i = 0; i < flight::kTensorCount; ++i) {
    store[static_cast<size_t>(i)].resize(static_cast<size_t>(
        flight::tensorShape(src.desc, static_cast<flight::TensorId>(i)).size()));
    for (float& v : store[static_cast<size_t>(i)]) {
      x = x * 1664525u + 1013904223u;  // LCG: deterministic weights in [-0.3, 0.3)
      v = 0.3f * (static_cast<float>(x >> 8) / 8388608.0f - 1.0f);
    }
    src.tensors.t[static_cast<size_t>(i)] =
        store[static_cast<size_t>(i)].empty() ? nullptr : store[static_cast<size_t>(i)].data();
  }
  src.norm = flight::identityNormalisation();
  size_t need = 0;
  (void)flight::writeWeightFile(src, nullptr, 0, &need);
  std::vector<uint8_t> f(need);
  EXPECT_EQ(flight::writeWeightFile(src, f.data(), f.size(), &need), flight::Status::kOk);
  return f;
}

TEST(NodeLogic, ActorHistoryHoldsTheCommandsSentAndRestartsWithTheSimulator) {
  constexpr uint32_t kH = 3;
  const std::vector<uint8_t> file = historyActorFile(kH);
  NodeLogic node;
  NodeConfig c;
  c.id = 0;
  c.mode = flight::ControllerMode::kActor;
  ASSERT_EQ(node.init(c, file.data(), file.size()), flight::Status::kOk);
  ASSERT_EQ(node.core().actionHistory().length(), static_cast<int>(kH));
  node.onMission(mission(1));
  std::vector<std::array<float, 4>> sent;
  for (uint32_t k = 0; k <= 10; ++k) {
    ASSERT_TRUE(node.onState(state(0, k, 0.3 + 0.01 * k, -0.1, 0.9), 0xA11CE));
    const auto cmd = node.takeCommand();
    ASSERT_TRUE(cmd.has_value());
    sent.push_back(cmd->u());
    node.takeBids();
  }
  for (uint32_t j = 0; j < kH; ++j) {
    const flight::Action h = node.core().actionHistory().at(static_cast<int>(j));
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(h[static_cast<size_t>(i)], sent[sent.size() - 1 - j][static_cast<size_t>(i)]);
  }
  // The restarted simulator (a new writer): its first command is computed from an empty
  // history, which then holds that command only.
  ASSERT_TRUE(node.onState(state(0, 0, -0.4, 0.2, 0.8), 0xB0B));
  const auto cmd = node.takeCommand();
  ASSERT_TRUE(cmd.has_value());
  EXPECT_EQ(node.counters().sim_restarts, 1u);
  const flight::Action h0 = node.core().actionHistory().at(0);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(h0[static_cast<size_t>(i)], cmd->u()[static_cast<size_t>(i)]);
  for (uint32_t j = 1; j < kH; ++j)
    EXPECT_EQ(node.core().actionHistory().at(static_cast<int>(j)), flight::Action{});
}

}  // namespace

// The wire shape codec (flight_node/mission_codec.hpp): every core shape round-trips, and a
// code the IDL does not define is refused with a status and leaves the output alone.
TEST(MissionCodec, ShapesRoundTripAndUnknownCodesAreRefused) {
  for (const auto s :
       {flight::FormationShape::kPolygon, flight::FormationShape::kLine, flight::FormationShape::kV,
        flight::FormationShape::kGrid, flight::FormationShape::kLayers}) {
    flight::FormationShape back = flight::FormationShape::kGrid;
    if (s == back) back = flight::FormationShape::kPolygon;
    ASSERT_EQ(flight_node::shapeFromWire(flight_node::shapeToWire(s), &back), flight::Status::kOk);
    EXPECT_EQ(back, s);
  }
  EXPECT_EQ(flight_node::shapeToWire(flight::FormationShape::kV), swarm_msgs::msg::SHAPE_V);
  for (const int code : {swarm_msgs::msg::SHAPE_LAYERS + 1, 42, 255}) {
    flight::FormationShape out = flight::FormationShape::kLine;
    EXPECT_EQ(flight_node::shapeFromWire(static_cast<uint8_t>(code), &out),
              flight::Status::kInvalidArgument)
        << code;
    EXPECT_EQ(out, flight::FormationShape::kLine);
  }
  // The layers travel with their spacing and count; a geometry the core refuses (a radius
  // the layers do not fit in, no layers) is refused on the wire too.
  flight::FormationSpec f;
  f.shape = flight::FormationShape::kLayers;
  f.size_m = 0.35f;
  f.layer_spacing_m = 0.25f;
  f.layer_count = 3;
  swarm_msgs::msg::FormationCommand m;
  flight_node::formationToWire(f, &m);
  flight::FormationSpec back;
  ASSERT_EQ(flight_node::formationFromWire(m, &back), flight::Status::kOk);
  EXPECT_EQ(back.shape, flight::FormationShape::kLayers);
  EXPECT_EQ(back.layer_count, 3);
  EXPECT_FLOAT_EQ(back.layer_spacing_m, 0.25f);
  m.radius_m(0.2);  // (3 - 1) / 2 * 0.25 = 0.25 > 0.2
  EXPECT_EQ(flight_node::formationFromWire(m, &back), flight::Status::kInvalidArgument);
  m.radius_m(0.35);
  m.layer_count(0);
  EXPECT_EQ(flight_node::formationFromWire(m, &back), flight::Status::kInvalidArgument);
}
