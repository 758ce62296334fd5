#pragma once
// swarm_view's network side, on Boost.Beast (WebSocket framing and HTTP parsing are Beast's):
//   - the Foxglove WebSocket endpoint (protocol.hpp) on ws_port;
//   - the web page (index.html, app.js, three.js from tools/view/web/node_modules) and
//     /config.json on http_port (0: no web page).
// Both bind `bind` (default loopback). One I/O thread runs every connection; publish() may be
// called from any thread and never blocks: each client's frames wait in its bounded queue,
// which drops the oldest, so a client that never reads neither stalls the caller (the DDS
// side) nor the other clients.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "swarm_view/protocol.hpp"

namespace swarm_view {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  std::uint16_t ws_port = 8765;
  std::uint16_t http_port = 8080;  ///< 0: no web page
  std::string web_dir;             ///< folder with index.html, app.js and node_modules/
  std::size_t queue_frames = 64;   ///< per-client send queue
  std::string name = "swarm_view";
  /// Declared in serverInfo (kCapabilityTime, kCapabilityParameters).
  std::vector<std::string> capabilities;
  /// getParameters / setParameters (called on the I/O thread); null: none. Must outlive the
  /// server.
  const ParameterHandler* parameters = nullptr;
  /// Called on the I/O thread for each connection, subscription and disconnection (one line,
  /// e.g. "client 2 subscribed to /swarm/scene"); empty: silent.
  std::function<void(const std::string&)> log;
};

struct ServerStats {
  int clients = 0;
  std::uint64_t dropped = 0;  ///< frames dropped over all clients, closed ones included
  std::uint64_t errors = 0;   ///< status errors sent (bad frames, bad ops)
};

/// DDS -> WebSocket latency: from the source timestamp of the newest DDS sample behind a
/// frame to the moment that frame's WebSocket write completed, over every client [ms].
struct LatencySummary {
  std::size_t frames = 0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

class Server {
 public:
  Server(ServerOptions options, std::vector<Channel> channels);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds both ports and starts the I/O thread. Throws std::runtime_error with a one-line
  /// reason (bad address, port in use).
  void start();
  void stop();
  std::uint16_t wsPort() const;
  std::uint16_t httpPort() const;

  /// True when some client subscribes to `channel_id` (so the caller can skip building it).
  bool wanted(std::uint32_t channel_id) const;
  /// How many clients subscribe to `channel_id` now.
  int subscribers(std::uint32_t channel_id) const;
  /// Queues `payload` for every client subscribed to `channel_id`. `origin_ns`: wall clock
  /// [ns since the epoch] of the DDS sample behind it, for latency(); 0: not measured.
  void publish(std::uint32_t channel_id, std::uint64_t timestamp_ns,
               std::shared_ptr<const std::string> payload, std::int64_t origin_ns = 0);
  /// Queues a Time message (capability `time`) for every client.
  void broadcastTime(std::uint64_t timestamp_ns);
  ServerStats stats() const;
  LatencySummary latency() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarm_view
