#include "swarm_view/protocol.hpp"

#include <nlohmann/json.hpp>

namespace swarm_view {

using nlohmann::json;

std::string serverInfoJson(const std::string& name, const std::string& session_id,
                           const std::vector<std::string>& capabilities) {
  return json{{"op", "serverInfo"},           {"name", name},
              {"capabilities", capabilities}, {"supportedEncodings", json::array()},
              {"metadata", json::object()},   {"sessionId", session_id}}
      .dump();
}

std::string advertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", "json"},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", "jsonschema"}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string statusJson(StatusLevel level, const std::string& message) {
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump();
}

std::string messageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                        std::string_view payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(static_cast<char>(0x01));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((subscription_id >> (8 * i)) & 0xFF));
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((timestamp_ns >> (8 * i)) & 0xFF));
  out.append(payload.data(), payload.size());
  return out;
}

std::string timeMessage(std::uint64_t timestamp_ns) {
  std::string out;
  out.push_back(static_cast<char>(0x02));
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((timestamp_ns >> (8 * i)) & 0xFF));
  return out;
}

SendQueue::SendQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

void SendQueue::push(Outgoing frame) {
  while (frames_.size() >= capacity_) {
    frames_.pop_front();
    ++dropped_;
  }
  frames_.push_back(std::move(frame));
}

bool SendQueue::pop(Outgoing& out) {
  if (frames_.empty()) return false;
  out = std::move(frames_.front());
  frames_.pop_front();
  return true;
}

ClientProtocol::ClientProtocol(const std::vector<Channel>& channels, std::size_t queue_capacity,
                               const ParameterHandler* parameters)
    : channels_(channels), parameters_(parameters), queue_(queue_capacity) {}

void ClientProtocol::open(const std::string& server_name, const std::string& session_id,
                          const std::vector<std::string>& capabilities) {
  queue_.push({false, serverInfoJson(server_name, session_id, capabilities)});
  queue_.push({false, advertiseJson(channels_)});
}

void ClientProtocol::error(const std::string& message) {
  ++errors_;
  queue_.push({false, statusJson(StatusLevel::kError, message)});
}

namespace {
// A JSON number that is a non-negative integer fitting uint32.
bool asId(const json& v, std::uint32_t& out) {
  if (!v.is_number_integer()) return false;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > 0xFFFFFFFFull) return false;
    out = static_cast<std::uint32_t>(u);
    return true;
  }
  const auto s = v.get<std::int64_t>();
  if (s < 0 || s > 0xFFFFFFFFll) return false;
  out = static_cast<std::uint32_t>(s);
  return true;
}
}  // namespace

void ClientProtocol::onText(std::string_view text) {
  const json msg = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (msg.is_discarded() || !msg.is_object()) {
    error("malformed message: not a JSON object");
    return;
  }
  const auto op = msg.find("op");
  if (op == msg.end() || !op->is_string()) {
    error("malformed message: no string field 'op'");
    return;
  }
  const std::string name = op->get<std::string>();
  if (name == "subscribe") {
    const auto subs = msg.find("subscriptions");
    if (subs == msg.end() || !subs->is_array()) {
      error("subscribe: 'subscriptions' must be an array");
      return;
    }
    subscribe(&*subs);
  } else if (name == "unsubscribe") {
    const auto ids = msg.find("subscriptionIds");
    if (ids == msg.end() || !ids->is_array()) {
      error("unsubscribe: 'subscriptionIds' must be an array");
      return;
    }
    unsubscribe(&*ids);
  } else if (name == "getParameters" && parameters_ != nullptr) {
    getParameters(msg);
  } else if (name == "setParameters" && parameters_ != nullptr) {
    setParameters(msg);
  } else {
    error("unsupported op '" + name + "'");
  }
}

void ClientProtocol::onBinary(std::size_t bytes) {
  error("binary client messages are not supported (got " + std::to_string(bytes) + " bytes)");
}

void ClientProtocol::subscribe(const void* json_subscriptions) {
  for (const auto& s : *static_cast<const json*>(json_subscriptions)) {
    std::uint32_t sub_id = 0, channel_id = 0;
    if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !asId(s["id"], sub_id) ||
        !asId(s["channelId"], channel_id)) {
      error("subscribe: each subscription needs integer 'id' and 'channelId'");
      continue;
    }
    bool known = false;
    for (const auto& c : channels_) known = known || c.id == channel_id;
    if (!known) {
      error("subscribe: no channel " + std::to_string(channel_id));
    } else if (by_subscription_.count(sub_id)) {
      error("subscribe: subscription id " + std::to_string(sub_id) + " is in use");
    } else if (by_channel_.count(channel_id)) {
      error("subscribe: channel " + std::to_string(channel_id) + " already subscribed");
    } else {
      by_subscription_[sub_id] = channel_id;
      by_channel_[channel_id] = sub_id;
    }
  }
}

void ClientProtocol::unsubscribe(const void* json_ids) {
  for (const auto& v : *static_cast<const json*>(json_ids)) {
    std::uint32_t sub_id = 0;
    if (!asId(v, sub_id)) {
      error("unsubscribe: subscription ids must be integers");
      continue;
    }
    const auto it = by_subscription_.find(sub_id);
    if (it == by_subscription_.end()) {
      error("unsubscribe: no subscription " + std::to_string(sub_id));
      continue;
    }
    by_channel_.erase(it->second);
    by_subscription_.erase(it);
  }
}

void ClientProtocol::parameterValues(const json& names, const json& id) {
  json list = json::array();
  for (const auto& p : parameters_->get()) {
    bool wanted = names.empty();
    for (const auto& n : names) wanted = wanted || n == p.value("name", "");
    if (wanted) list.push_back(p);
  }
  json out{{"op", "parameterValues"}, {"parameters", list}};
  if (id.is_string()) out["id"] = id;
  queue_.push({false, out.dump()});
}

void ClientProtocol::getParameters(const json& msg) {
  const auto names = msg.find("parameterNames");
  if (names == msg.end() || !names->is_array()) {
    error("getParameters: 'parameterNames' must be an array");
    return;
  }
  for (const auto& n : *names) {
    if (!n.is_string()) {
      error("getParameters: parameter names must be strings");
      return;
    }
  }
  parameterValues(*names, msg.value("id", json()));
}

void ClientProtocol::setParameters(const json& msg) {
  const auto params = msg.find("parameters");
  if (params == msg.end() || !params->is_array()) {
    error("setParameters: 'parameters' must be an array");
    return;
  }
  json names = json::array();
  for (const auto& p : *params) {
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string()) {
      error("setParameters: each parameter needs a string 'name'");
      continue;
    }
    const std::string name = p["name"].get<std::string>();
    const std::string why = parameters_->set(name, p.value("value", json()));
    if (!why.empty()) {
      error("setParameters: " + name + ": " + why);
      continue;
    }
    names.push_back(name);
  }
  // The new values (also without an id: the client's Parameters panel shows them).
  if (!names.empty()) parameterValues(names, msg.value("id", json()));
}

void ClientProtocol::time(std::uint64_t timestamp_ns) {
  queue_.push({true, timeMessage(timestamp_ns)});
}

bool ClientProtocol::subscribed(std::uint32_t channel_id) const {
  return by_channel_.count(channel_id) != 0;
}

void ClientProtocol::publish(std::uint32_t channel_id, std::uint64_t timestamp_ns,
                             std::string_view payload, std::int64_t origin_ns) {
  const auto it = by_channel_.find(channel_id);
  if (it == by_channel_.end()) return;
  queue_.push({true, messageData(it->second, timestamp_ns, payload), origin_ns});
}

}  // namespace swarm_view
