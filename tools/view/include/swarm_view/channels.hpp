#pragma once
// The channels swarm_view advertises: one home for their ids, topics and schema names (the
// program, the shipped Foxglove layout's test and the README name them from here).
#include <cstdint>

namespace swarm_view {

struct ChannelSpec {
  std::uint32_t id;
  const char* topic;
  const char* schema_name;
};

inline constexpr ChannelSpec kSceneChannel{1, "/swarm/scene", "foxglove.SceneUpdate"};
inline constexpr ChannelSpec kTfChannel{2, "/swarm/tf", "foxglove.FrameTransforms"};
inline constexpr ChannelSpec kMetricsChannel{3, "/swarm/metrics", "swarm.Metrics"};
inline constexpr ChannelSpec kChannelSpecs[] = {kSceneChannel, kTfChannel, kMetricsChannel};

/// JSON Schema of /swarm/metrics (the foxglove.* schemas come from @foxglove/schemas).
/// `replay` is present only while swarm_view replays a finished run (--replay).
inline constexpr const char* kMetricsSchema =
    R"({"type":"object","properties":{"step":{"type":"integer"},"time_s":{"type":"number"},)"
    R"("live":{"type":"integer"},"swarm_error_m":{"type":["number","null"]},)"
    R"("slot_error_m":{"type":["number","null"]},"last_event":{"type":"string"},)"
    R"("events":{"type":"array","items":{"type":"object","properties":{)"
    R"("n":{"type":"integer"},"text":{"type":"string"}},"required":["n","text"]}},)"
    R"("replay":{"type":"object","properties":{"playing":{"type":"boolean"},)"
    R"("speed":{"type":"number"},"time_s":{"type":"number"},"start_s":{"type":"number"},)"
    R"("end_s":{"type":"number"},"step":{"type":"integer"},"first_step":{"type":"integer"},)"
    R"("last_step":{"type":"integer"}}}},)"
    R"("required":["step","time_s","live","swarm_error_m","slot_error_m","last_event","events"]})";

}  // namespace swarm_view
