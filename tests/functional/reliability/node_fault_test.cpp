// Faults at the flight node's message boundary (NodeLogic, no DDS): what a node must do
// when a peer's stream goes bad. Complements tests/unit/node (single hostile messages) with
// long-running fault patterns and the findings of the NodeLogic fuzzer
// (docs/reliability.md, tests/fuzz/fuzz_node_logic.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "flight/core/frames.hpp"
#include "flight_node/node_logic.hpp"
#include "flight_node/transport_faults.hpp"
#include "weight_file_oracle.hpp"

namespace {

namespace msg = swarm_msgs::msg;
using flight_node::NodeConfig;
using flight_node::NodeLogic;

msg::UavState state(int id, uint32_t step, const std::array<double, 3>& p,
                    uint8_t status = msg::UAV_ALIVE) {
  msg::UavState s;
  s.id(static_cast<uint16_t>(id));
  s.step(step);
  s.time_s(step * flight::kControlDt_s);
  s.pos_m(p);
  s.vel_m_s({0, 0, 0});
  s.quat_wxyz({1, 0, 0, 0});
  s.omega_rad_s({0, 0, 0});
  s.status(status);
  return s;
}

// n PID nodes on a circle; every step each live node hears every live peer and itself,
// then the bids are flooded until quiet (what the reliable bid topic delivers).
class Swarm {
 public:
  explicit Swarm(int n) : nodes(static_cast<size_t>(n)), live(static_cast<size_t>(n), true) {
    msg::FormationCommand m;
    m.seq(1);
    m.target_m({0.0, 0.0, 1.0});
    m.shape(msg::SHAPE_POLYGON);
    m.radius_m(0.4);
    for (int i = 0; i < n; ++i) {
      NodeConfig c;
      c.id = i;
      c.mode = flight::ControllerMode::kPid;
      EXPECT_EQ(nodes[static_cast<size_t>(i)].init(c, nullptr, 0), flight::Status::kOk);
      const double a = 2.0 * M_PI * i / n + 0.3;
      pos.push_back({1.0 * std::cos(a), 1.0 * std::sin(a), 1.0});
      nodes[static_cast<size_t>(i)].onMission(m);
    }
  }
  // `extra(i)` may inject messages into node i's stream before its own state.
  template <class Extra>
  void step(Extra extra) {
    ++k;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!live[i]) continue;
      for (size_t j = 0; j < nodes.size(); ++j)
        if (live[j] && j != i) nodes[i].onState(state(static_cast<int>(j), k, pos[j]));
      extra(i);
      nodes[i].onState(state(static_cast<int>(i), k, pos[i]));
      last_cmd[i] = nodes[i].takeCommand();
    }
    for (int guard = 0; guard < 100000; ++guard) {
      std::vector<msg::AuctionBid> bus;
      for (size_t i = 0; i < nodes.size(); ++i)
        if (live[i])
          for (auto& b : nodes[i].takeBids()) bus.push_back(b);
      if (bus.empty()) return;
      for (const auto& b : bus)
        for (size_t i = 0; i < nodes.size(); ++i)
          if (live[i]) nodes[i].onBid(b);
    }
    ADD_FAILURE() << "bids never stopped";
  }
  void step() {
    step([](size_t) {});
  }
  bool agreed(int n_live) const {
    std::set<int> slots;
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!live[i]) continue;
      if (!nodes[i].auctionConverged()) return false;
      slots.insert(nodes[i].assignedSlot());
    }
    return static_cast<int>(slots.size()) == n_live && *slots.begin() == 0 &&
           *slots.rbegin() == n_live - 1;
  }

  std::vector<NodeLogic> nodes;
  std::vector<bool> live;
  std::vector<std::array<double, 3>> pos;
  std::array<std::optional<msg::MotorCommand>, 8> last_cmd{};
  uint32_t k = 0;
};

// A peer that keeps broadcasting garbage (NaN / inf / absurd positions) is as good as
// silent: every such state is rejected, the others keep finite commands, and the peer is
// failed at its deadline and the rest re-form over the remaining live set.
TEST(NodeFaults, PeerBroadcastingGarbageIsFailedAtItsDeadline) {
  Swarm s(4);
  for (int i = 0; i < 3; ++i) s.step();
  ASSERT_TRUE(s.agreed(4));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  s.live[2] = false;  // node 2 no longer delivers valid states ...
  const uint32_t fail_after = NodeConfig{}.fail_after_steps;
  uint32_t detected = 0;
  for (uint32_t t = 1; t <= fail_after + 5; ++t) {
    s.step([&](size_t i) {  // ... only garbage, every step, to every node
      const std::array<double, 3> bad[] = {{nan, 0, 1}, {0, inf, 1}, {1e9, 0, 1}};
      for (const auto& p : bad) EXPECT_FALSE(s.nodes[i].onState(state(2, s.k, p)));
    });
    for (size_t i = 0; i < 4; ++i) {
      if (!s.live[i]) continue;
      ASSERT_TRUE(s.last_cmd[i].has_value());
      for (float u : s.last_cmd[i]->u()) EXPECT_TRUE(std::isfinite(u) && std::fabs(u) <= 1.0f);
    }
    if (detected == 0 && (s.nodes[0].liveMask() & 0b100u) == 0) detected = t;
  }
  EXPECT_EQ(detected, fail_after + 1) << "garbage must not count as a sign of life";
  EXPECT_TRUE(s.agreed(3));
  EXPECT_EQ(s.nodes[0].counters().rejected_states, 3u * (fail_after + 5));
}

// FINDING F2 (docs/reliability.md): a single accepted state of a peer stamped far in the
// future (a corrupt or replayed `step`) sets its last-seen step ahead of ours, and the
// deadline check `own_step - last_seen > fail_after_steps` is then negative for as long as
// the bogus step lies ahead: the peer can die and is never failed, so the swarm never
// re-forms. NodeConfig::max_step_jump says "a state step this far from ours is rejected"
// but only the past direction is checked (flight/node/src/node_logic.cpp, onState, peer
// branch). Fails until future steps beyond max_step_jump are rejected too.
TEST(NodeFaults, PeerStateFromTheFarFutureDoesNotKeepADeadPeerAlive) {
  Swarm s(3);
  for (int i = 0; i < 3; ++i) s.step();
  ASSERT_TRUE(s.agreed(3));
  // One corrupt state of peer 2, step 4e9, delivered to node 0; then peer 2 dies silently.
  s.nodes[0].onState(state(2, 4000000000u, s.pos[2]));
  s.live[2] = false;
  for (uint32_t t = 0; t < NodeConfig{}.fail_after_steps + 5; ++t) s.step();
  EXPECT_EQ(s.nodes[1].liveMask() & 0b100u, 0u) << "control: node 1 did fail peer 2";
  EXPECT_EQ(s.nodes[0].liveMask() & 0b100u, 0u)
      << "node 0 still believes dead peer 2 is alive (its last-seen step is in the future)";
}

// F3 (docs/reliability.md): MotorCommand.slot is "formation slot the node flies to; -1
// while unassigned" (idl/Swarm.idl) and swarm_sim writes it to trajectory.csv. Commit
// 85c2b6c never set it (every command said slot 0); the guard against that coming back.
TEST(NodeFaults, MotorCommandCarriesTheAssignedSlot) {
  NodeLogic lone;
  NodeConfig c;
  c.id = 0;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(lone.init(c, nullptr, 0), flight::Status::kOk);
  ASSERT_TRUE(lone.onState(state(0, 1, {0.0, 0.0, 1.0})));
  auto cmd = lone.takeCommand();
  ASSERT_TRUE(cmd.has_value());
  EXPECT_EQ(cmd->slot(), -1) << "no mission, no auction: the command must say unassigned";

  Swarm s(3);
  for (int i = 0; i < 4; ++i) s.step();
  ASSERT_TRUE(s.agreed(3));
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(s.last_cmd[i].has_value());
    EXPECT_EQ(s.last_cmd[i]->slot(), s.nodes[i].assignedSlot()) << "node " << i;
  }
}

// FINDING F6 (docs/reliability.md, found by tests/fuzz/fuzz_node_logic): onMission checks
// radius_m > 0 on the double, but the core uses it as a float; a tiny positive radius
// (1e-300, a denormal) becomes 0.0f, formationSlots() then refuses it, and every later
// startEpoch() silently returns: after that mission the node never re-auctions (a failed
// peer is never replaced) and flies to its hold point while assignedSlot() still names a
// slot. Fails until onMission checks the float value (or a physical minimum radius).
TEST(NodeFaults, MissionWithARadiusThatIsZeroAsAFloatIsRejected) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(n.init(c, nullptr, 0), flight::Status::kOk);
  for (double r : {1e-300, std::numeric_limits<double>::denorm_min(), 1e-46}) {
    msg::FormationCommand m;
    m.seq(1);
    m.target_m({0.0, 0.0, 1.0});
    m.shape(msg::SHAPE_POLYGON);
    m.radius_m(r);
    EXPECT_FALSE(n.onMission(m)) << "radius " << r << " is 0 as a float";
  }
}

// FINDING F7 (docs/reliability.md): a finite own state whose velocity is a float denormal
// (|v| < 1.2e-38 m/s; the DDS double 1e-40 passes validState) gives the GAT query vector a
// denormal max |x|; the activation quantisation (flight/core/src/actor.cpp, `inv =
// kActivationQMax / max_abs` then `static_cast<int>(x * inv)`) computes inv = inf and
// converts +-inf / NaN to int: undefined behaviour (x86 yields INT_MIN, Arm saturates, so
// hosts and the MCU disagree). Observable as a failure only under clang's
// -fsanitize=undefined or GCC's -fsanitize=float-cast-overflow (not in the `debug`
// preset's -fsanitize=undefined for GCC); otherwise the test checks the command equals
// the one for v = 0.
TEST(NodeFaults, DenormalOwnVelocityGivesTheSameCommandAsZeroVelocity) {
  static const std::vector<uint8_t> w =
      swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(6, 5, 7, 9), 2026);
  auto command = [&](double vx) {
    NodeLogic n;
    NodeConfig c;
    c.mode = flight::ControllerMode::kActor;
    EXPECT_EQ(n.init(c, w.data(), w.size()), flight::Status::kOk);
    auto s = state(0, 1, {0.0, 0.0, 1.0});
    s.vel_m_s({vx, 0.0, 0.0});
    EXPECT_TRUE(n.onState(s));
    return n.takeCommand();
  };
  const auto ref = command(0.0), tiny = command(1e-40);
  ASSERT_TRUE(ref && tiny);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(tiny->u()[k], ref->u()[k], 1e-4f);
}

// States arriving for steps already answered (duplicated / reordered by the bus): an
// older step is never answered again; a repeat of the latest step may be (the simulator
// re-publishes a state it got no answer to) but only with the identical command; a burst
// of them does not stall the node: the next fresh step is answered.
TEST(NodeFaults, DuplicateAndReorderedOwnStatesNeverGiveADifferentCommand) {
  Swarm s(2);
  for (int i = 0; i < 15; ++i) s.step();  // k >= 10: the replayed steps below stay positive
  NodeLogic& n = s.nodes[0];
  const uint32_t k = s.k;
  ASSERT_TRUE(s.last_cmd[0].has_value());
  const msg::MotorCommand answered = *s.last_cmd[0];
  for (uint32_t back = 0; back < 50; ++back) {
    const uint32_t step = k - back % 10;
    EXPECT_TRUE(n.onState(state(0, step, s.pos[0])));
    const auto again = n.takeCommand();
    if (step != k) {
      EXPECT_FALSE(again.has_value()) << "old step " << step << " answered again";
    } else if (again) {
      EXPECT_EQ(again->step(), k);
      EXPECT_EQ(again->u(), answered.u()) << "a different command for an answered step";
      EXPECT_EQ(again->slot(), answered.slot());
    }
  }
  EXPECT_EQ(n.counters().stale_states, 50u);
  s.step();
  ASSERT_TRUE(s.last_cmd[0].has_value());
  EXPECT_EQ(s.last_cmd[0]->step(), k + 1);
}

// FINDING F13 (docs/reliability.md, found by tests/fuzz/fuzz_node_logic): validState bounds
// position, speed and the quaternion norm but not the angular rate, and checks finiteness
// on the doubles only. An own state with omega = 1e300 rad/s (finite) is accepted, becomes
// inf as a float, FlightCore refuses the self state (u = 0, kStepSelfStateInvalid) and
// computeCommand labels that command CMD_ACTOR even in PID mode: a bogus state silently
// becomes "the actor commanded hover thrust". Fails until validState bounds |omega| (and
// checks the float conversion) or the invalid-self-state command gets its own label.
TEST(NodeFaults, AbsurdAngularRateIsRejectedNotFlownAsAnActorCommand) {
  NodeLogic n;
  NodeConfig c;
  c.mode = flight::ControllerMode::kPid;
  ASSERT_EQ(n.init(c, nullptr, 0), flight::Status::kOk);
  auto s = state(0, 1, {0.0, 0.0, 1.0});
  s.omega_rad_s({1e300, 0.0, 0.0});
  const bool accepted = n.onState(s);
  const auto cmd = n.takeCommand();
  EXPECT_FALSE(accepted) << "|omega| = 1e300 rad/s accepted as a valid state";
  if (cmd)
    EXPECT_EQ(cmd->source(), msg::CMD_PID)
        << "PID node labelled its command " << int(cmd->source());
}

// FINDING F12 (docs/reliability.md): TransportFaults (the --state-delay injection, commit
// c5e5f5b) releases held states from the front of a FIFO while `front().step() + delay
// <= own_step`. One held state stamped ahead of the node (a peer ahead after a simulator
// restart, or F2's corrupt step) blocks every state queued behind it until its step comes
// (up to 1000 steps, the clear() threshold): all peers go silent and are failed after
// fail_after_steps. Fails until release() orders by due step or future stamps are
// dropped on admission.
TEST(NodeFaults, DelayInjectionIsNotBlockedByOneFutureStampedState) {
  flight_node::TransportFaults tf(0.0, 2, 1);  // no loss, 2 steps (20 ms) delay
  tf.admit(state(1, 500, {0.0, 0.0, 1.0}));    // peer 1, stamped 500 steps ahead
  size_t delivered = 0;
  for (uint32_t k = 1; k <= 50; ++k) {
    tf.admit(state(2, k, {0.5, 0.0, 1.0}));  // peer 2, on time
    tf.release(k, [&](const msg::UavState& st) { delivered += st.id() == 2 ? 1 : 0; });
  }
  EXPECT_EQ(delivered, 48u) << "peer 2's states (due at own step k + 2) were held back";
}

}  // namespace
