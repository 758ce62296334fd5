#include "swarm_app/fault_plan.hpp"

#include <cctype>
#include <istream>
#include <limits>
#include <utility>

#include <CLI/CLI.hpp>

namespace swarm_app {
namespace {

// Decimal digits only (no sign, no blanks), within [0, max].
bool parseNumber(const std::string& s, unsigned long long max, unsigned long long* out) {
  if (s.empty() || s.size() > 20) return false;
  unsigned long long v = 0;
  for (const char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    const unsigned long long d = static_cast<unsigned long long>(c - '0');
    if (v > (max - d) / 10) return false;
    v = v * 10 + d;
  }
  *out = v;
  return true;
}

bool parseStep(const std::string& s, std::uint32_t* out) {
  unsigned long long v = 0;
  if (!parseNumber(s, std::numeric_limits<std::uint32_t>::max(), &v)) return false;
  *out = static_cast<std::uint32_t>(v);
  return true;
}

bool parseId(const std::string& s, int* out) {
  unsigned long long v = 0;
  if (!parseNumber(s, static_cast<unsigned long long>(kMaxNodeId), &v)) return false;
  *out = static_cast<int>(v);
  return true;
}

std::vector<std::string> splitColons(const std::string& s) {
  std::vector<std::string> parts(1);
  for (const char c : s) {
    if (c == ':') {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

const std::string kIdRange = "ID 0-" + std::to_string(kMaxNodeId);

template <class T>
std::istream& readPlan(std::istream& in, T& out) {
  std::string text;
  std::getline(in, text, '\0');  // the whole value, colons and blanks included
  if (!parsePlan(text, &out).empty()) in.setstate(std::ios::failbit);
  return in;
}

// CLI11 check: the parser's reason, which CLI11 prints after the option's name.
template <class T>
CLI::Validator planCheck() {
  return CLI::Validator(
      [](std::string& text) {
        T plan;
        return parsePlan(text, &plan);
      },
      "");
}

}  // namespace

std::string parsePlan(const std::string& text, NodeKill* out) {
  const auto p = splitColons(text);
  NodeKill k;
  if (p.size() != 2 || !parseId(p[0], &k.id) || !parseStep(p[1], &k.step))
    return "wants ID:STEP (" + kIdRange + ", e.g. 3:400), got '" + text + "'";
  *out = k;
  return "";
}

std::string parsePlan(const std::string& text, NodePause* out) {
  const auto p = splitColons(text);
  NodePause q;
  if (p.size() != 3 || !parseId(p[0], &q.id) || !parseStep(p[1], &q.stop) ||
      !parseStep(p[2], &q.resume) || q.resume <= q.stop)
    return "wants ID:STEP:STEP2 with STEP2 > STEP (" + kIdRange + ", e.g. 3:600:1000), got '" +
           text + "'";
  *out = q;
  return "";
}

std::string parsePlan(const std::string& text, StepCommand* out) {
  const auto colon = text.find(':');
  StepCommand c;
  if (colon == std::string::npos || colon + 1 >= text.size() ||
      !parseStep(text.substr(0, colon), &c.step))
    return "wants STEP:COMMAND, got '" + text + "'";
  c.command = text.substr(colon + 1);
  *out = std::move(c);
  return "";
}

std::istream& operator>>(std::istream& in, NodeKill& out) {
  return readPlan(in, out);
}
std::istream& operator>>(std::istream& in, NodePause& out) {
  return readPlan(in, out);
}
std::istream& operator>>(std::istream& in, StepCommand& out) {
  return readPlan(in, out);
}

void addFaultOptions(CLI::App& app, FaultPlan& plan) {
  app.add_option("--kill", plan.kills,
                 "fault injection: SIGKILL flight_node ID when the sim "
                 "reaches STEP (ID:STEP, repeatable)")
      ->type_name("ID:STEP")
      ->check(planCheck<NodeKill>());
  app.add_option("--pause", plan.pauses,
                 "fault injection: SIGSTOP flight_node ID when the sim "
                 "reaches STEP, SIGCONT at STEP2 (ID:STEP:STEP2, repeatable; a stalled node the "
                 "sim fails for silence and re-admits once it answers again)")
      ->type_name("ID:STEP:STEP2")
      ->check(planCheck<NodePause>());
  app.add_option("--at-step", plan.commands,
                 "run a shell command when the sim reaches STEP "
                 "(STEP:COMMAND, repeatable; e.g. cut a link); its exit status is logged")
      ->type_name("STEP:COMMAND")
      ->check(planCheck<StepCommand>());
  app.add_option("--restart-sim", plan.restart_sim_at,
                 "fault injection: SIGKILL swarm_sim when "
                 "it reaches STEP and start a fresh one (the world restarts from the scenario's "
                 "start; the flight nodes keep running); the first run's ground truth is kept as "
                 "trajectory_before_restart.csv")
      ->type_name("STEP")
      ->check(CLI::Range(0LL, 10000000LL));
  app.add_option("--restart-gap-ms", plan.restart_gap_ms,
                 "time without a simulator between the "
                 "kill and the restart")
      ->type_name("MS")
      ->check(CLI::Range(0, 60000))
      ->capture_default_str();
}

FaultSchedule::FaultSchedule(FaultPlan plan)
    : plan_(std::move(plan)), stopped_(plan_.pauses.size(), false) {}

bool FaultSchedule::pending() const {
  return !plan_.kills.empty() || !plan_.pauses.empty() || !plan_.commands.empty() ||
         (plan_.restart_sim_at >= 0 && !restarted_);
}

std::vector<FaultAction> FaultSchedule::due(std::uint32_t step,
                                            const std::function<bool(int)>& node_exists) {
  using Kind = FaultAction::Kind;
  std::vector<FaultAction> out;
  if (!restarted_ && plan_.restart_sim_at >= 0 &&
      static_cast<long long>(step) >= plan_.restart_sim_at) {
    restarted_ = true;
    out.push_back({Kind::kRestartSim, -1, ""});
    return out;
  }
  for (auto it = plan_.commands.begin(); it != plan_.commands.end();) {
    if (step >= it->step) {
      out.push_back({Kind::kCommand, -1, it->command});
      it = plan_.commands.erase(it);
    } else {
      ++it;
    }
  }
  for (std::size_t i = 0; i < plan_.pauses.size();) {
    const NodePause& p = plan_.pauses[i];
    if (!node_exists(p.id)) {
      ++i;
    } else if (!stopped_[i] && step >= p.stop) {
      out.push_back({Kind::kStopNode, p.id, ""});
      stopped_[i] = true;
      ++i;
    } else if (stopped_[i] && step >= p.resume) {
      out.push_back({Kind::kContinueNode, p.id, ""});
      plan_.pauses.erase(plan_.pauses.begin() + static_cast<std::ptrdiff_t>(i));
      stopped_.erase(stopped_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  for (auto it = plan_.kills.begin(); it != plan_.kills.end();) {
    if (step >= it->step && node_exists(it->id)) {
      out.push_back({Kind::kKillNode, it->id, ""});
      it = plan_.kills.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

}  // namespace swarm_app
