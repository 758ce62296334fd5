#include "swarm_dds/scheduling.hpp"

#include <sched.h>

#include <cerrno>
#include <cstring>

namespace swarm_dds {

bool parseSchedPolicy(const std::string& text, SchedPolicy& out, std::string& error) {
  if (text == "other") {
    out = SchedPolicy::kOther;
    return true;
  }
  if (text == "batch") {
    out = SchedPolicy::kBatch;
    return true;
  }
  if (text == "idle") {
    out = SchedPolicy::kIdle;
    return true;
  }
  error = "unknown scheduling policy '" + text + "' (expected other, batch or idle)";
  return false;
}

const char* schedPolicyName(SchedPolicy p) {
  switch (p) {
    case SchedPolicy::kBatch:
      return "batch";
    case SchedPolicy::kIdle:
      return "idle";
    case SchedPolicy::kOther:
      break;
  }
  return "other";
}

bool applySchedPolicy(SchedPolicy p, std::string& error) {
  sched_param param{};
  param.sched_priority = 0;  // the only priority of SCHED_OTHER, SCHED_BATCH and SCHED_IDLE
  const int policy = p == SchedPolicy::kBatch  ? SCHED_BATCH
                     : p == SchedPolicy::kIdle ? SCHED_IDLE
                                               : SCHED_OTHER;
  if (sched_setscheduler(0, policy, &param) != 0) {
    error = std::string("cannot set scheduling policy ") + schedPolicyName(p) + ": " +
            std::strerror(errno);
    return false;
  }
  return true;
}

bool applySchedPolicy(const std::string& name, std::string& error) {
  SchedPolicy p = SchedPolicy::kOther;
  return parseSchedPolicy(name, p, error) && applySchedPolicy(p, error);
}

}  // namespace swarm_dds
