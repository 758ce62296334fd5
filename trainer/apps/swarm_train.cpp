// swarm_train: trains the formation policy (MADDPG family) on the in-process Simbody swarm.
#include <trainer/train_loop.hpp>

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{
      "swarm_train: MADDPG / PER-MADDPG / MADDPG-GAT / PER-MADDPG-GAT on the Simbody swarm"};
  trainer::RunOptions opt;
  std::string algo = "per-maddpg-gat";
  app.add_option("--config", opt.config_path,
                 "training config YAML (e.g. configs/train/pentagon_2x64.yaml)");
  app.add_option("--algo", algo, "maddpg | per-maddpg | maddpg-gat | per-maddpg-gat | td3")
      ->check(CLI::IsMember({"maddpg", "per-maddpg", "maddpg-gat", "per-maddpg-gat", "td3"}));
  app.add_option("--seed", opt.seed, "random seed");
  app.add_option("--steps", opt.steps,
                 "env steps (summed over sim groups); default: config algo.total_steps")
      ->check(CLI::PositiveNumber);
  app.add_option(
      "--out", opt.out_dir,
      "output directory (episodes.csv, eval.csv, checkpoint.bin, actor.qw, manifest.json)");
  app.add_option("--resume", opt.resume_dir,
                 "continue the run in this directory from its last checkpoint");
  app.add_option("--attention", opt.attention,
                 "GAT keys/values: distance (dp) | kinematic (dp, dv)")
      ->check(CLI::IsMember({"distance", "kinematic"}));
  app.add_option("--td3", opt.td3,
                 "1: twin critics + target smoothing + delayed actor; 0: plain MADDPG critic")
      ->check(CLI::Range(0, 1));
  app.add_option("--obs-noise", opt.obs_noise,
                 "observation noise, multiple of L2F's levels (0.001 m, 0.002 m/s)")
      ->check(CLI::Range(0.0f, 100.0f));
  app.add_option("--randomise", opt.randomise, "randomise mass and motor lag by +- this fraction")
      ->check(CLI::Range(0.0f, 0.5f));
  app.add_option("--groups", opt.groups, "independent swarms in one Simbody system")
      ->check(CLI::Range(1, 64));
  app.add_option("--uavs", opt.uavs, "UAVs per swarm (the centralized critic's size)")
      ->check(CLI::Range(1, 32));
  app.add_option(
         "--uavs-min", opt.uavs_min,
         "varying N: each episode flies between this many and --uavs UAVs in the matching polygon")
      ->check(CLI::Range(1, 32));
  app.add_flag("--quiet", opt.quiet, "no progress lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "swarm_train: " << e.what() << "\n";  // one line, non-zero exit
    return 2;
  }
  for (int i = 0; i < argc; ++i) opt.command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    if (opt.resume_dir.empty()) {
      if (opt.config_path.empty())
        throw std::invalid_argument("--config is required (or --resume DIR)");
      if (opt.out_dir.empty()) throw std::invalid_argument("--out is required");
    }
    opt.algo = trainer::parseAlgo(algo);
    return trainer::runTraining(opt);
  } catch (const std::exception& e) {
    std::cerr << "swarm_train: " << e.what() << "\n";
    return 1;
  }
}
