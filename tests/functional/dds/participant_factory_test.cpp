// The factory's default participant must announce only shared-memory or 127.0.0.1
// locators: nothing another host could reach, so no DDS traffic leaves this machine.
#include <gtest/gtest.h>

#include <iostream>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastrtps/utils/IPLocator.h>

#include "swarm_dds/participant_factory.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

struct Seen {
  std::vector<Locator_t> locators;
  std::vector<Locator_t> user;  // default (user data) unicast locators
  std::string name;
};

class DiscoveryProbe : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT)
      return;
    std::lock_guard<std::mutex> lock(m_);
    Seen s;
    s.name = info.info.m_participantName.to_string();
    const auto& p = info.info;
    for (const auto& l : p.metatraffic_locators.unicast) s.locators.push_back(l);
    for (const auto& l : p.metatraffic_locators.multicast) s.locators.push_back(l);
    for (const auto& l : p.default_locators.unicast) s.locators.push_back(l);
    for (const auto& l : p.default_locators.unicast) s.user.push_back(l);
    for (const auto& l : p.default_locators.multicast) s.locators.push_back(l);
    seen_.push_back(s);
    cv_.notify_all();
  }
  bool waitFor(const std::string& name, Seen& out, std::chrono::seconds timeout) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, timeout, [&] {
      for (const auto& s : seen_)
        if (s.name == name) {
          out = s;
          return true;
        }
      return false;
    });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<Seen> seen_;
};

bool isLocalOnly(const Locator_t& l) {
  if (l.kind == LOCATOR_KIND_SHM) return true;
  if (l.kind == LOCATOR_KIND_UDPv4 || l.kind == LOCATOR_KIND_TCPv4) {
    return IPLocator::toIPv4string(l) == "127.0.0.1";
  }
  return false;  // IPv6 or anything else is not part of the default
}

// Two participants from the factory, an observer and `name`: what the observer saw `name`
// announce, or nothing if it never discovered it within 10 s.
std::optional<Seen> announcedBy(const std::string& name) {
  swarm_dds::ParticipantOptions probe_opts;
  probe_opts.name = "probe";
  probe_opts.domain_id = swarm_dds::domainFromEnv(11);
  DiscoveryProbe probe;
  dds::DomainParticipant* observer = swarm_dds::createParticipant(probe_opts);
  if (observer == nullptr) return std::nullopt;
  observer->set_listener(&probe);
  swarm_dds::ParticipantOptions opts = probe_opts;
  opts.name = name;
  dds::DomainParticipant* subject = swarm_dds::createParticipant(opts);
  Seen seen;
  const bool found = subject != nullptr && probe.waitFor(name, seen, std::chrono::seconds(10));
  observer->set_listener(nullptr);
  swarm_dds::destroyParticipant(subject);
  swarm_dds::destroyParticipant(observer);
  if (!found) return std::nullopt;
  return seen;
}

TEST(ParticipantFactory, DefaultParticipantAnnouncesOnlyLoopbackAndShm) {
  const std::optional<Seen> seen = announcedBy("subject");
  ASSERT_TRUE(seen) << "two factory participants on loopback never discovered each other";
  ASSERT_FALSE(seen->locators.empty());
  bool has_shm = false;
  for (const auto& l : seen->locators) {
    std::cout << "announced: " << l << "\n";
    EXPECT_TRUE(isLocalOnly(l)) << "announced locator leaves the host: " << l;
    has_shm = has_shm || l.kind == LOCATOR_KIND_SHM;
  }
  EXPECT_TRUE(has_shm) << "shared memory transport is not in use";
}

// User data goes over shared memory only (UDP carries discovery): with both transports in
// the endpoints' locators Fast DDS 2.9 sent every best-effort sample once per transport.
TEST(ParticipantFactory, DefaultParticipantSendsUserDataOverShmOnly) {
  const std::optional<Seen> seen = announcedBy("subject-user");
  ASSERT_TRUE(seen);
  ASSERT_FALSE(seen->user.empty()) << "no user-data locator announced";
  for (const auto& l : seen->user) EXPECT_EQ(l.kind, LOCATOR_KIND_SHM) << l;
}

TEST(ParticipantFactory, BadProfileFileIsAClearError) {
  swarm_dds::ParticipantOptions opts;
  opts.profile_file = "/nonexistent/profile.xml";
  try {
    swarm_dds::createParticipant(opts);
    FAIL() << "a missing profile file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profile.xml"), std::string::npos);
  }
}

TEST(ParticipantFactory, DomainOutOfRangeIsRejected) {
  swarm_dds::ParticipantOptions opts;
  opts.domain_id = 500;
  EXPECT_THROW(swarm_dds::createParticipant(opts), std::runtime_error);
}

}  // namespace
