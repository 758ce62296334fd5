#pragma once
// Topic names, QoS and type traits: the one source of truth for what travels on the bus.
// Names follow ROS 2's DDS mapping ("rt/" prefix, types generated with -typeros2), so ROS 2
// tools on the same domain see them (e.g. as /swarm/uav_state).
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "swarm_msgs/SwarmPubSubTypes.h"

namespace swarm_dds {

namespace msg = swarm_msgs::msg;

/// The QoS families (docs/design.md#dds-topics-and-qos).
enum class Kind {
  State,    ///< best effort, keep last 1 per UAV, deadline (offered; requested by watchers)
  Command,  ///< reliable, keep last
  Mission,  ///< reliable, transient local, keep last 1
  Auction,  ///< reliable, transient local
  Event,    ///< reliable, transient local, keep last
};

/// Deadline on the state topic [s]: a UAV's state unseen for this long counts as missing.
/// At 100 Hz this is 50 control periods; lockstep runs faster than real time, so only a
/// stall or a dead simulator trips it.
inline constexpr double kStateDeadline_s = 0.5;

/// From this many expected readers on, a State writer publishes asynchronously (one message
/// per reader per step instead of one per state; topics.cpp has the measurements).
inline constexpr int kGroupStatesFromReaders = 12;

/// `readers`: how many readers the writer expects (0: unknown, few).
eprosima::fastdds::dds::DataWriterQos writerQos(Kind kind, int readers = 0);
/// `watch_deadline`: request the kind's deadline (State only) so that missed deadlines are
/// reported; readers that ignore the status leave it off (see topics.cpp for the cost).
eprosima::fastdds::dds::DataReaderQos readerQos(Kind kind, bool watch_deadline = false);
/// An observer's reader (a monitor such as swarm_view, not part of the control loop): the
/// kind's QoS, but best effort and keep last 1, so a writer never keeps, repairs or resends a
/// sample for it, and no deadline. It sees the newest sample of each instance; of a reliable
/// kind it may miss one (docs/design.md#dds-topics-and-qos).
eprosima::fastdds::dds::DataReaderQos observerReaderQos(Kind kind);

template <class T>
struct TopicTraits;

template <>
struct TopicTraits<msg::UavState> {
  using PubSub = msg::UavStatePubSubType;
  static constexpr const char* kName = "rt/swarm/uav_state";
  static constexpr Kind kKind = Kind::State;
};
template <>
struct TopicTraits<msg::MotorCommand> {
  using PubSub = msg::MotorCommandPubSubType;
  static constexpr const char* kName = "rt/swarm/motor_command";
  static constexpr Kind kKind = Kind::Command;
};
template <>
struct TopicTraits<msg::FormationCommand> {
  using PubSub = msg::FormationCommandPubSubType;
  static constexpr const char* kName = "rt/swarm/formation_command";
  static constexpr Kind kKind = Kind::Mission;
};
template <>
struct TopicTraits<msg::AuctionBid> {
  using PubSub = msg::AuctionBidPubSubType;
  static constexpr const char* kName = "rt/swarm/auction_bid";
  static constexpr Kind kKind = Kind::Auction;
};
template <>
struct TopicTraits<msg::SimEvent> {
  using PubSub = msg::SimEventPubSubType;
  static constexpr const char* kName = "rt/swarm/sim_event";
  static constexpr Kind kKind = Kind::Event;
};

}  // namespace swarm_dds
