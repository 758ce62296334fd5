#pragma once
// Conversion between the auction's core message (flight::BidMessage) and its DDS type
// (swarm_msgs::msg::AuctionBid). On the wire an unassigned slot (-1) is 0xFFFF.
#include <cstdint>

#include "flight/core/auction.hpp"
#include "swarm_msgs/Swarm.h"

namespace flight_node {

inline constexpr uint16_t kNoSlotOnWire = 0xFFFF;

inline flight::BidMessage fromWire(const swarm_msgs::msg::AuctionBid& b) {
  flight::BidMessage m;
  m.bidder = b.bidder();
  m.epoch = b.epoch();
  m.live_mask = b.live_mask();
  m.round = b.round();
  m.slot = b.slot() == kNoSlotOnWire ? -1 : b.slot();
  m.price = static_cast<float>(b.price());
  m.assigned = b.assigned();
  m.start_pos_m = {b.start_pos_m()[0], b.start_pos_m()[1], b.start_pos_m()[2]};
  m.start_step = b.start_step();
  return m;
}

inline swarm_msgs::msg::AuctionBid toWire(const flight::BidMessage& m) {
  swarm_msgs::msg::AuctionBid b;
  b.bidder(static_cast<uint16_t>(m.bidder));
  b.epoch(m.epoch);
  b.live_mask(m.live_mask);
  b.round(m.round);
  b.slot(m.slot < 0 ? kNoSlotOnWire : static_cast<uint16_t>(m.slot));
  b.price(m.price);
  b.assigned(m.assigned);
  b.start_pos_m({m.start_pos_m[0], m.start_pos_m[1], m.start_pos_m[2]});
  b.start_step(m.start_step);
  return b;
}

}  // namespace flight_node
