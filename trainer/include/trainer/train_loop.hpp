#pragma once
// The swarm_train run: data collection over several sim groups, MADDPG updates, per-episode
// CSV log, periodic deterministic evaluation, atomic checkpoints and resume, export of
// actor.qw (flight core writer) and manifest.json. Its pure-logic phases (options and
// run.json, update schedule, chunked-lag plan, export choice) are in run_phases.hpp.
#include <trainer/config.hpp>
#include <trainer/env.hpp>
#include <trainer/maddpg.hpp>
#include <trainer/run_phases.hpp>

#include <string>

namespace trainer {

/// Runs deterministic evaluation episodes (fixed seeds) with the learner's actor.
EvalResult evaluate(Learner& learner, SwarmEnv& env, std::uint64_t seed);

/// Whole training run; returns the process exit code.
int runTraining(const RunOptions& opt);

}  // namespace trainer
