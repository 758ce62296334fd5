#include "swarm_dds/participant_factory.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "swarm_dds/shm_sweep.hpp"

namespace swarm_dds {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

Locator_t loopbackLocator() {
  Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(loc, 127, 0, 0, 1);
  return loc;  // port 0: Fast DDS derives the well-known ports from domain and index
}

// The shared-memory unicast locator for this participant's user data. Its address carries
// the host id that peers check, which only the transport knows how to form, so a transport
// object is asked for it. Empty when shared memory is not usable here.
//
// Its port is unique per process and participant instead of the well-known port Fast DDS
// derives from the participant index: a participant that was SIGKILLed leaves its port
// behind, and a restarted one that got the same index (swarm_run --restart-sim) would
// reopen that port number while every peer keeps pushing into its cached mapping of the dead
// one (the restarted simulator then never heard a command). Ports above 65535 cannot clash
// with the well-known ones, which are UDP port numbers.
std::vector<Locator_t> shmUnicastLocator(const rtps::SharedMemTransportDescriptor& shm) {
  std::vector<Locator_t> out;
  if (::access("/dev/shm", W_OK) != 0) return out;
  static std::atomic<std::uint32_t> instance{0};
  const std::uint32_t port =
      65536u + (static_cast<std::uint32_t>(::getpid()) << 8) + (instance.fetch_add(1) & 0xFFu);
  std::unique_ptr<rtps::TransportInterface> t(shm.create_transport());
  eprosima::fastrtps::rtps::LocatorList_t list;
  if (t == nullptr || !t->getDefaultUnicastLocators(list, port)) return out;
  for (const Locator_t& loc : list) {
    if (loc.kind == LOCATOR_KIND_SHM) out.push_back(loc);
  }
  return out;
}

dds::DomainParticipantQos loopbackQos(const ParticipantOptions& opts) {
  dds::DomainParticipantQos qos;
  qos.name(opts.name);
  qos.transport().use_builtin_transports = false;

  auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
  shm->maxInitialPeersRange = opts.max_peers;
  // Port health check (F18, docs/reliability.md). Every process that has a port open runs a
  // watchdog that declares the port broken when a listener waiting on it has not ticked for
  // healthy_check_timeout_ms (default 1 s; a waiting listener ticks every third of it), and the
  // writers then regenerate the port: remove its segment and create a new one. A flight_node
  // stopped for a few seconds (SIGSTOP, a debugger, a starved host) triggered that, and with
  // several writers regenerating at once, about 1 run in 10, one of them took the port for a
  // zombie ("Zombie. Reset the port") and removed the segment the simulator had already moved
  // to without marking it broken: the simulator kept writing into that unlinked segment while
  // the resumed node listened on a newer one, and never heard its state again (/proc maps:
  // swarm_sim on a "(deleted)" inode of the port, the node on the current one). 10 s: a
  // listener stalled for up to ~6.6 s (two thirds of it) is never declared broken, so nothing
  // is regenerated. A dead process's port is still found at once when it is opened (its lock
  // file is released: Fast DDS's zombie check); what waits longer is a writer pushing into a
  // dead reader's port it already had open (the port fills, later samples are dropped, until
  // the participant's lease ends) and, rarely, the first open of an idle live port (up to a
  // third of the timeout while its listener's tick is not yet due). Longer stalls: the node's
  // comms watchdog (flight_node_main.cpp).
  shm->healthy_check_timeout_ms(10000);
  auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = opts.max_peers;
  qos.transport().user_transports.push_back(shm);
  qos.transport().user_transports.push_back(udp);

  auto& builtin = qos.wire_protocol().builtin;
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(loopbackLocator());
  // Announce unicast loopback only: with a non-empty unicast list and an empty multicast
  // list Fast DDS announces no multicast metatraffic locator.
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(loopbackLocator());
  auto& def = qos.wire_protocol();
  def.default_multicast_locator_list.clear();
  // User data over shared memory only; UDP stays for discovery (metatraffic above). With
  // both transports in the endpoints' locators Fast DDS 2.9 sent every best-effort sample
  // twice, once per transport (strace: 25 UDP sends per 5-UAV lockstep round from swarm_sim),
  // each copy waking every subscriber's UDP receive thread only to be dropped as a
  // duplicate. All participants of this default live on this host, so SHM reaches them all;
  // without /dev/shm the transports' default locators (SHM + UDP) are kept.
  def.default_unicast_locator_list.clear();
  for (const Locator_t& loc : shmUnicastLocator(*shm)) {
    def.default_unicast_locator_list.push_back(loc);
  }
  // Participants announce themselves every 3 s by default; a late joiner (a UAV added
  // mid-flight) whose first announcements crossed with a peer's then waited up to 3 s for
  // its mission and bids. 0.5 s bounds that; the lease stays 10 announcements long.
  builtin.discovery_config.leaseDuration_announcementperiod = {0, 500000000};
  builtin.discovery_config.leaseDuration = {5, 0};
  return qos;
}

}  // namespace

int domainFromEnv(int fallback) {
  const char* env = std::getenv("SWARM_DDS_DOMAIN");
  if (env == nullptr || *env == '\0') return fallback;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 232) {
    throw std::runtime_error("SWARM_DDS_DOMAIN must be an integer in [0, 232]");
  }
  return static_cast<int>(v);
}

dds::DomainParticipant* createParticipant(const ParticipantOptions& opts) {
  if (opts.domain_id < 0 || opts.domain_id > 232) {
    throw std::runtime_error("DDS domain id must be in [0, 232], got " +
                             std::to_string(opts.domain_id));
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (opts.profile_file.empty()) {
    // Once per process: what dead processes left in /dev/shm (shm_sweep.hpp); the unique
    // port numbers above would otherwise leave every run's files behind for good.
    static std::once_flag swept;
    std::call_once(swept, [] { (void)sweepStaleSharedMemory(); });
    qos = loopbackQos(opts);
  } else {
    // Fast DDS 2.9 trap: a copy of PARTICIPANT_QOS_DEFAULT ignores loaded XML profiles; the
    // default QoS has to be fetched again after load_XML_profiles_file().
    if (factory->load_XML_profiles_file(opts.profile_file) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load DDS profile '" + opts.profile_file + "'");
    }
    factory->get_default_participant_qos(qos);
    qos.name(opts.name);
  }
  dds::DomainParticipant* p =
      factory->create_participant(static_cast<dds::DomainId_t>(opts.domain_id), qos);
  if (p == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + opts.name + "' on domain " +
                             std::to_string(opts.domain_id));
  }
  return p;
}

void destroyParticipant(dds::DomainParticipant* participant) {
  if (participant == nullptr) return;
  participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
}

}  // namespace swarm_dds
