// Fuzz target: the flight node's message handlers (flight_node::NodeLogic::onState /
// onBid / onMission), driven as a small swarm of 1-4 nodes that hear each other's states
// and bids the way the DDS bus delivers them, with hostile messages injected into any
// node's stream: NaN, inf, huge and denormal values, unknown and duplicate ids, stale,
// repeated and far-future steps, forged epochs / live masks / rounds / slots / prices,
// nodes killed and rejoining, missions changing shape or radius mid-auction.
//
// Invariants checked after every handler call:
//  * no crash / UB / hang (every loop here is bounded; libFuzzer -timeout catches the rest);
//  * accept/reject agrees with an independent statement of each message's validity
//    (validState / onMission / onBid rules of node_logic.cpp): nothing invalid is accepted;
//  * a MotorCommand is produced only by an own state (a repeat of the last answered step
//    may be answered again, with the identical command), carries the node's id and that
//    state's step, has finite u in [-1, 1] and the node's assigned slot (-1 while
//    unassigned); in PID mode its source is CMD_PID;
//  * assignedSlot() is -1 or in [0, popcount(liveMask())), and >= 0 once converged;
//  * currentTarget(), when present, is finite;
//  * every bid a node publishes passes its peers' onBid validation and names itself.
//
// Input layout: header (mode, swarm size, first id, fail_after_steps), then ops of a
// selector byte plus operands (see the switch below). ByteReader returns 0 past the end.
#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "flight/core/frames.hpp"
#include "flight_node/node_logic.hpp"
#include "fuzz_input.hpp"
#include "weight_file_oracle.hpp"

namespace {

namespace msg = swarm_msgs::msg;
using flight_node::NodeConfig;
using flight_node::NodeLogic;
using swarm_fuzz::ByteReader;

const std::vector<uint8_t>& actorWeights() {
  static const std::vector<uint8_t> w =
      swarm_fuzz::makeValidFile(swarm_fuzz::gatDescriptor(6, 5, 7, 9), 2026);
  return w;
}

int popcount(uint64_t m) {
  return static_cast<int>(std::bitset<64>(m).count());
}

bool fin3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Independent statement of what a node must accept (node_logic.hpp contract).
bool stateShouldBeAccepted(const msg::UavState& s, const NodeConfig& c) {
  if (s.id() >= flight::kMaxAgents) return false;
  if (!fin3(s.pos_m()) || !fin3(s.vel_m_s()) || !fin3(s.omega_rad_s())) return false;
  double qn = 0.0;
  for (double q : s.quat_wxyz()) {
    if (!std::isfinite(q)) return false;
    qn += q * q;
  }
  if (!(qn >= 0.25 && qn <= 2.25)) return false;
  for (double p : s.pos_m())
    if (!(std::fabs(p) <= 1000.0)) return false;
  const auto& v = s.vel_m_s();
  if (!(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) <= c.max_speed_m_s)) return false;
  for (double w : s.omega_rad_s())  // F13 fix: |omega| bounded (gyro range)
    if (!(std::fabs(w) <= c.max_rate_rad_s)) return false;
  return s.status() <= msg::UAV_LAGGING;
}

bool missionShouldBeAccepted(const msg::FormationCommand& m) {
  const auto& t = m.target_m();
  const double w = flight::kMapHalfWidth_m, h = flight::kMapHeight_m;
  return fin3(t) && std::fabs(t[0]) <= w && std::fabs(t[1]) <= w && t[2] > 0.0 && t[2] <= h &&
         std::isfinite(m.radius_m()) && m.radius_m() >= 0.05 &&  // F6 fix
         m.radius_m() <= w && m.shape() <= msg::SHAPE_GRID;
}

// Finding F6: a radius that is positive as a double but 0 as the float the core uses
// (below ~1.4e-45, e.g. a denormal) passes onMission, and every later formationSlots()
// fails: no new epoch can start, currentTarget() is empty while assignedSlot() is not.
bool degenerateRadius(const msg::FormationCommand& m) {
  return m.radius_m() > 0.0 && !(static_cast<float>(m.radius_m()) > 0.0f);
}

bool bidShouldBeAccepted(const msg::AuctionBid& b) {
  return b.bidder() < flight::kMaxAgents && std::isfinite(b.price()) &&
         std::fabs(b.price()) <= 1e6 && b.slot() < flight::kMaxAgents &&
         (b.live_mask() >> b.bidder() & 1u) != 0;
}

struct Node {
  NodeConfig cfg;
  NodeLogic logic;
  bool alive = true;                          // the harness still delivers its own state
  std::optional<msg::MotorCommand> last_cmd;  // the last new command it produced
  bool have_mission = false;
  uint32_t mission_seq = 0;
  std::array<double, 3> pos{};
};

class Swarm {
 public:
  Swarm(ByteReader& in) : in_(in) {
    const uint8_t head = in.u8();
    const bool actor = (head & 1u) != 0;
    const int n = 1 + ((head >> 1) & 3);
    const int first = in.u8() % (flight::kMaxAgents - n + 1);
    const uint32_t fail_after = 1 + in.u8() % 40;
    nodes_.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      Node& nd = nodes_[static_cast<size_t>(i)];
      nd.cfg.id = first + i;
      nd.cfg.mode = actor ? flight::ControllerMode::kActor : flight::ControllerMode::kPid;
      nd.cfg.fail_after_steps = fail_after;
      const auto& w = actorWeights();
      FUZZ_CHECK(nd.logic.init(nd.cfg, actor ? w.data() : nullptr, actor ? w.size() : 0) ==
                 flight::Status::kOk);
      const double a = 6.2831853 * i / n;
      nd.pos = {0.8 * std::cos(a), 0.8 * std::sin(a), 1.0};
    }
  }

  void run() {
    for (int op = 0; op < 200 && !in_.empty(); ++op) {
      const uint8_t sel = in_.u8();
      Node& target = nodes_[in_.u8() % nodes_.size()];
      switch (sel % 10) {
        case 0:
        case 1:
        case 2:
          tick(sel);
          break;
        case 3:
          hostileState(target);
          break;
        case 4:
          hostileBid(target);
          break;
        case 5:
          mission(sel, target);
          break;
        case 6:
          kill(target, (sel & 16u) != 0);
          break;
        case 7:
          target.alive = true;
          break;
        case 8:
          target.pos = {in_.value(-2.9, 2.9), in_.value(-2.9, 2.9), in_.value(0.05, 2.9)};
          break;
        default:
          flush();
          break;
      }
    }
  }

 private:
  // Delivers one state to one node and checks the accept decision and its outputs.
  void deliverState(Node& nd, const msg::UavState& s) {
    const bool ok = nd.logic.onState(s);
    FUZZ_CHECK(ok == stateShouldBeAccepted(s, nd.cfg));
    auto cmd = nd.logic.takeCommand();
    if (cmd && nd.last_cmd && cmd->step() == nd.last_cmd->step()) {
      // A repeated state of the step last answered may be answered again (the simulator
      // re-publishes a state it got no answer to), but only with the very same command.
      FUZZ_CHECK(ok && s.id() == nd.cfg.id);
      FUZZ_CHECK(cmd->u() == nd.last_cmd->u() && cmd->slot() == nd.last_cmd->slot() &&
                 cmd->source() == nd.last_cmd->source());
    } else if (cmd) {
      nd.last_cmd = cmd;
      FUZZ_CHECK(ok && s.id() == nd.cfg.id);
      FUZZ_CHECK(cmd->id() == nd.cfg.id && cmd->step() == s.step());
      for (float u : cmd->u()) FUZZ_CHECK(std::isfinite(u) && u >= -1.0f && u <= 1.0f);
      FUZZ_CHECK(cmd->source() <= msg::CMD_FALLBACK);
      if (cmd->slot() != nd.logic.assignedSlot() && std::getenv("SWARM_FUZZ_VERBOSE") != nullptr)
        std::fprintf(stderr,
                     "node %d step %u: command slot %d, assignedSlot %d, converged %d, "
                     "target %d, live 0x%llx epoch %u\n",
                     nd.cfg.id, s.step(), cmd->slot(), nd.logic.assignedSlot(),
                     nd.logic.auctionConverged(), nd.logic.currentTarget().has_value(),
                     static_cast<unsigned long long>(nd.logic.liveMask()), nd.logic.epoch());
      FUZZ_CHECK(cmd->slot() == nd.logic.assignedSlot());  // idl: -1 unassigned
      // F13 (fixed): also for a state that overflows as a float (omega = 1e300 was refused
      // by the core and labelled CMD_ACTOR).
      if (nd.cfg.mode == flight::ControllerMode::kPid) FUZZ_CHECK(cmd->source() == msg::CMD_PID);
    }
    checkNode(nd);
  }

  void deliverBid(Node& nd, const msg::AuctionBid& b) {
    const bool ok = nd.logic.onBid(b);
    FUZZ_CHECK(ok == bidShouldBeAccepted(b));
    FUZZ_CHECK(!nd.logic.takeCommand());
    checkNode(nd);
  }

  void checkNode(Node& nd) {
    const int32_t slot = nd.logic.assignedSlot();
    if (!(slot == -1 || (slot >= 0 && slot < popcount(nd.logic.liveMask()))) &&
        std::getenv("SWARM_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "node %d: slot %d, live 0x%llx, epoch %u, step %u, target %d\n",
                   nd.cfg.id, slot, static_cast<unsigned long long>(nd.logic.liveMask()),
                   nd.logic.epoch(), nd.logic.lastStep(), nd.logic.currentTarget().has_value());
    FUZZ_CHECK(slot == -1 || (slot >= 0 && slot < popcount(nd.logic.liveMask())));
    // F14: an agent can be "converged" without a slot; currentTarget() then indexes -1.
    FUZZ_CHECK(!nd.logic.auctionConverged() || nd.logic.assignedSlot() >= 0);
    if (const auto t = nd.logic.currentTarget()) {
      FUZZ_CHECK(std::isfinite((*t)[0]) && std::isfinite((*t)[1]) && std::isfinite((*t)[2]));
    }
    for (const auto& b : nd.logic.takeBids()) {
      FUZZ_CHECK(b.bidder() == nd.cfg.id);
      FUZZ_CHECK(bidShouldBeAccepted(b));  // peers must not reject what we publish
      bus_.push_back(b);
    }
  }

  msg::UavState plainState(const Node& nd, uint32_t step) const {
    msg::UavState s;
    s.id(static_cast<uint16_t>(nd.cfg.id));
    s.step(step);
    s.time_s(step * flight::kControlDt_s);
    s.pos_m(nd.pos);
    s.vel_m_s({0.0, 0.0, 0.0});
    s.quat_wxyz({1.0, 0.0, 0.0, 0.0});
    s.omega_rad_s({0.0, 0.0, 0.0});
    s.status(msg::UAV_ALIVE);
    return s;
  }

  // One control step: every node hears every live peer's state, then its own; bids flow.
  void tick(uint8_t sel) {
    switch ((sel >> 4) % 8) {
      case 0:
        break;  // duplicate step
      case 1:
        step_ -= std::min<uint32_t>(step_, 1 + in_.u8());
        break;  // back in time
      case 2:
        step_ += 2 + in_.u8();
        break;  // missed steps
      case 3:
        step_ = in_.u32();
        break;  // arbitrary (restart, wrap)
      default:
        step_ += 1;
        break;
    }
    for (Node& nd : nodes_) {
      if (!nd.alive) continue;
      for (const Node& peer : nodes_)
        if (&peer != &nd && peer.alive) deliverState(nd, plainState(peer, step_));
      deliverState(nd, plainState(nd, step_));
    }
    flush();
  }

  void flush() {
    for (int guard = 0; guard < 2000 && !bus_.empty(); ++guard) {
      std::vector<msg::AuctionBid> round;
      round.swap(bus_);
      for (const auto& b : round)
        for (Node& nd : nodes_)
          if (nd.alive) deliverBid(nd, b);
    }
    bus_.clear();
  }

  uint16_t pickId(const Node& target) {
    const uint8_t s = in_.u8();
    switch (s % 4) {
      case 0:
        return static_cast<uint16_t>(target.cfg.id);
      case 1:
        return static_cast<uint16_t>(nodes_[s / 4 % nodes_.size()].cfg.id);
      case 2:
        return static_cast<uint16_t>(s / 4);  // any id below 64
      default:
        return in_.u16();  // anything, 64..65535 included
    }
  }

  uint32_t pickStep(const Node& target) {
    const uint32_t own = target.logic.lastStep();
    const uint8_t s = in_.u8();
    switch (s % 5) {
      case 0:
        return own;
      case 1:
        return own + 1;
      case 2:
        return own - std::min<uint32_t>(own, in_.u8());
      case 3:
        return own + in_.u16();
      default:
        return in_.u32();
    }
  }

  void hostileState(Node& target) {
    msg::UavState s;
    s.id(pickId(target));
    s.step(pickStep(target));
    s.time_s(in_.value(0.0, 100.0));
    s.pos_m({in_.value(-3, 3), in_.value(-3, 3), in_.value(0, 3)});
    s.vel_m_s({in_.value(-2, 2), in_.value(-2, 2), in_.value(-2, 2)});
    s.quat_wxyz({in_.value(-1, 1), in_.value(-1, 1), in_.value(-1, 1), in_.value(-1, 1)});
    s.omega_rad_s({in_.value(-5, 5), in_.value(-5, 5), in_.value(-5, 5)});
    const uint8_t st = in_.u8();
    s.status(st < 200 ? st % 5 : st);
    deliverState(target, s);
    flush();
  }

  void hostileBid(Node& target) {
    msg::AuctionBid b;
    b.bidder(pickId(target));
    const uint8_t e = in_.u8();
    const uint32_t ep = target.logic.epoch();
    b.epoch(e % 4 == 3 ? in_.u32() : ep + (e % 4) - 1);
    const uint8_t m = in_.u8();
    const uint64_t live = target.logic.liveMask();
    b.live_mask(m % 3 == 0 ? live : m % 3 == 1 ? live ^ (uint64_t{1} << (m / 4 % 64)) : in_.u64());
    const uint8_t r = in_.u8();
    b.round(r < 200 ? r % 8 : in_.u32());
    const uint8_t sl = in_.u8();
    b.slot(sl < 200 ? sl % 8 : in_.u16());
    b.price(in_.value(-1.0, 5.0));
    b.assigned(in_.boolean());
    deliverBid(target, b);
    flush();
  }

  void mission(uint8_t sel, Node& target) {
    msg::FormationCommand m;
    const uint8_t q = in_.u8();
    seq_ = q % 4 == 0 ? seq_ : q % 4 == 1 ? seq_ + 1 : in_.u32();
    m.seq(seq_);
    m.target_m({in_.value(-3, 3), in_.value(-3, 3), in_.value(0, 3)});
    m.waypoint_index(in_.u16());
    const uint8_t sh = in_.u8();
    m.shape(sh < 200 ? sh % 4 : sh);
    m.radius_m(in_.value(0.0, 1.5));
    m.land(in_.boolean());
    for (Node& nd : nodes_) {
      if ((sel & 16u) != 0 && &nd != &target) continue;  // only one node hears it
      const bool ok = nd.logic.onMission(m);
      FUZZ_CHECK(ok == missionShouldBeAccepted(m));
      FUZZ_CHECK(!(ok && degenerateRadius(m)));                    // F6 (fixed)
      if (ok && (!nd.have_mission || m.seq() > nd.mission_seq)) {  // applied, not a repeat
        nd.have_mission = true;
        nd.mission_seq = m.seq();
      }
      FUZZ_CHECK(!nd.logic.takeCommand());
      checkNode(nd);
    }
    flush();
  }

  void kill(Node& victim, bool announce) {
    victim.alive = false;
    if (!announce) return;  // silent: peers must notice through the deadline
    msg::UavState s = plainState(victim, step_);
    s.status(msg::UAV_REMOVED);
    for (Node& nd : nodes_)
      if (nd.alive) deliverState(nd, s);
    flush();
  }

  ByteReader& in_;
  std::vector<Node> nodes_;
  std::vector<msg::AuctionBid> bus_;
  uint32_t step_ = 0;
  uint32_t seq_ = 1;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ByteReader in(data, size);
  Swarm swarm(in);
  swarm.run();
  return 0;
}
