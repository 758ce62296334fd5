#pragma once
// Export of the trained actor to the flight core's .qw weight file (via its writer), and
// atomic file writes (tmp + fsync + rename) for checkpoints and exports.
#include <trainer/networks.hpp>

#include <flight/core/actor.hpp>
#include <flight/core/observation.hpp>
#include <flight/core/weight_file.hpp>

#include <array>
#include <string>
#include <vector>

namespace trainer {

/// Row-major (out x in) float copies of the actor's tensors in flight::TensorId order.
struct ExportedTensors {
  flight::ActorDescriptor desc{};
  std::array<std::vector<float>, flight::kTensorCount> data;
  flight::FloatTensors view() const;
};
ExportedTensors exportTensors(const Actor& actor);

/// Serialises the actor into .qw bytes (int8, golden pair computed by the core writer).
std::vector<std::uint8_t> buildWeightFile(const Actor& actor, const flight::Normalisation& norm,
                                          const flight::ObservationConfig& obs_cfg,
                                          const flight::Provenance& prov);

/// Writes bytes to path atomically: path.tmp, fsync, rename. Throws on failure.
void writeFileAtomic(const std::string& path, const std::string& bytes);
void writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes);
std::vector<std::uint8_t> readFileBytes(const std::string& path);

}  // namespace trainer
