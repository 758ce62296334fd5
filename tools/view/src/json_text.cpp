#include "swarm_view/json_text.hpp"

namespace swarm_view {

namespace {
constexpr const char* kHoleMarker = "<swarm_view json hole ";
}  // namespace

nlohmann::json JsonTemplate::hole(int k) {
  return kHoleMarker + std::to_string(k) + ">";
}

JsonTemplate::JsonTemplate(const nlohmann::json& j) {
  const std::string text = j.dump();
  const std::string marker = std::string("\"") + kHoleMarker;
  std::size_t from = 0;
  for (std::size_t at; (at = text.find(marker, from)) != std::string::npos;) {
    const std::size_t end = text.find(">\"", at);
    const int k = std::stoi(text.substr(at + marker.size(), end - at - marker.size()));
    text_.push_back(text.substr(from, at - from));
    order_.push_back(k);
    from = end + 2;
  }
  text_.push_back(text.substr(from));
}

void JsonTemplate::append(std::string& out, const std::vector<std::string_view>& values) const {
  for (std::size_t i = 0; i < order_.size(); ++i) {
    out += text_[i];
    out += values[static_cast<std::size_t>(order_[i])];
  }
  out += text_.back();
}

PointWriter::PointWriter() : p_({{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}) {}

void PointWriter::append(std::string& out, double x, double y, double z) {
  p_["x"] = x;
  p_["y"] = y;
  p_["z"] = z;
  out += p_.dump();
}

}  // namespace swarm_view
