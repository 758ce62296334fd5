#pragma once
// The Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1) as swarm_view speaks it,
// without any network: the server's JSON messages, the binary Message Data header, and one
// client's subscriptions and bounded send queue. server.hpp moves these bytes over
// Boost.Beast; the unit tests drive them directly.
//
// Supported: serverInfo, status, advertise, Message Data, Time and (with a ParameterHandler,
// capability `parameters`) parameterValues (sent); subscribe, unsubscribe and (with a
// ParameterHandler) getParameters, setParameters (received). Any other client op, a
// malformed text frame or a binary frame gets one status message (level error) naming the
// problem; the connection stays open.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace swarm_view {

/// The subprotocol a client must offer in its WebSocket handshake.
inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

/// One advertised channel (spec "Advertise"). Encoding is always json here.
struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;  ///< e.g. foxglove.SceneUpdate
  std::string schema;       ///< JSON Schema text (may be empty when not installed)
};

enum class StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

/// Server capabilities (spec "Server Info") swarm_view may declare.
inline constexpr const char* kCapabilityTime = "time";
inline constexpr const char* kCapabilityParameters = "parameters";

std::string serverInfoJson(const std::string& name, const std::string& session_id,
                           const std::vector<std::string>& capabilities = {});
std::string advertiseJson(const std::vector<Channel>& channels);
std::string statusJson(StatusLevel level, const std::string& message);
/// Binary Message Data: opcode 0x01, uint32 subscription id, uint64 timestamp [ns] (both
/// little-endian), then the payload.
std::string messageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                        std::string_view payload);
/// Binary Time (capability `time`): opcode 0x02, uint64 timestamp [ns] little-endian.
std::string timeMessage(std::uint64_t timestamp_ns);

/// One frame to send: text (JSON) or binary.
struct Outgoing {
  bool binary = false;
  std::string data;
  /// Wall clock [ns since the epoch] of the DDS sample behind a Message Data frame (its
  /// source timestamp), for the DDS -> WebSocket latency; 0: none.
  std::int64_t origin_ns = 0;
};

/// The server's parameters (capability `parameters`): what getParameters reads and what
/// setParameters changes. Called on the thread that drives the ClientProtocol.
struct ParameterHandler {
  /// Every parameter, as spec Parameter objects {"name": ..., "value": ...}.
  std::function<nlohmann::json()> get;
  /// Sets one parameter; returns "" or a one-line reason it was refused.
  std::function<std::string(const std::string& name, const nlohmann::json& value)> set;
};

/// Bounded FIFO that drops the oldest frame when full and counts what it dropped, so a
/// client that does not read never holds more than `capacity` frames.
class SendQueue {
 public:
  explicit SendQueue(std::size_t capacity);
  void push(Outgoing frame);
  /// Moves the oldest frame into `out`; false when empty.
  bool pop(Outgoing& out);
  std::size_t size() const { return frames_.size(); }
  std::size_t capacity() const { return capacity_; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::size_t capacity_;
  std::deque<Outgoing> frames_;
  std::uint64_t dropped_ = 0;
};

/// One connected client: what it subscribed to and what waits to be sent to it.
class ClientProtocol {
 public:
  /// `parameters` (may be null: no getParameters / setParameters) must outlive this.
  ClientProtocol(const std::vector<Channel>& channels, std::size_t queue_capacity,
                 const ParameterHandler* parameters = nullptr);

  /// Queues serverInfo (declaring `capabilities`) and the advertisement of every channel (on
  /// connection).
  void open(const std::string& server_name, const std::string& session_id,
            const std::vector<std::string>& capabilities = {});
  /// Handles one text frame from the client.
  void onText(std::string_view text);
  /// Handles one binary frame from the client (none is supported: a status error).
  void onBinary(std::size_t bytes);
  /// Queues `payload` as Message Data if this client subscribed to `channel_id`.
  void publish(std::uint32_t channel_id, std::uint64_t timestamp_ns, std::string_view payload,
               std::int64_t origin_ns = 0);
  /// Queues a Time message.
  void time(std::uint64_t timestamp_ns);

  bool subscribed(std::uint32_t channel_id) const;
  std::size_t subscriptionCount() const { return by_subscription_.size(); }
  SendQueue& queue() { return queue_; }
  const SendQueue& queue() const { return queue_; }
  /// Status messages of level error queued so far (bad frames, bad ops).
  std::uint64_t errors() const { return errors_; }

 private:
  void error(const std::string& message);
  void subscribe(const void* json_subscriptions);
  void unsubscribe(const void* json_ids);
  void getParameters(const nlohmann::json& msg);
  void setParameters(const nlohmann::json& msg);
  void parameterValues(const nlohmann::json& names, const nlohmann::json& id);

  const std::vector<Channel>& channels_;
  const ParameterHandler* parameters_;
  SendQueue queue_;
  std::map<std::uint32_t, std::uint32_t> by_subscription_;  // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> by_channel_;       // channel id -> subscription id
  std::uint64_t errors_ = 0;
};

}  // namespace swarm_view
