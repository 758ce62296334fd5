// Writes a few small, valid `.qw` files with the core's writer (flight::writeWeightFile):
// the seed corpus of the weight-file fuzzer (tests/fuzz/corpus/weight_file/).
//   fuzz_make_weight_seeds DIR
#include <cstdio>
#include <string>

#include "weight_file_oracle.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  struct Seed {
    const char* name;
    flight::ActorDescriptor desc;
    uint32_t seed;
  };
  const Seed seeds[] = {
      {"gat_dn3_tiny.qw", swarm_fuzz::gatDescriptor(3, 1, 1, 1), 1},
      {"gat_dn3_small.qw", swarm_fuzz::gatDescriptor(3, 4, 4, 8), 2},
      {"gat_dn6_small.qw", swarm_fuzz::gatDescriptor(6, 5, 7, 9), 3},
      {"mlp_small.qw", swarm_fuzz::mlpDescriptor(8), 4},
      // Format v2's fields: an action history and tanh hidden layers.
      {"mlp_small_h3_tanh.qw", swarm_fuzz::withHistory(swarm_fuzz::mlpDescriptor(8), 3), 5},
      {"gat_dn3_small_h2_tanh.qw",
       swarm_fuzz::withHistory(swarm_fuzz::gatDescriptor(3, 4, 4, 8), 2), 6},
  };
  for (const Seed& s : seeds) {
    const auto bytes = swarm_fuzz::makeValidFile(s.desc, s.seed);
    if (bytes.empty() || !swarm_fuzz::oracleAccepts(bytes.data(), bytes.size())) {
      std::fprintf(stderr, "%s: writer failed\n", s.name);
      return 1;
    }
    const std::string path = std::string(argv[1]) + "/" + s.name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
      std::fprintf(stderr, "%s: cannot write\n", path.c_str());
      return 1;
    }
    std::fclose(f);
    std::printf("%s %zu bytes\n", path.c_str(), bytes.size());
  }
  return 0;
}
