#pragma once
// The one DDS participant factory of the project. Every program creates its participant
// here, so that the default keeps all traffic on this machine:
//   - built-in transports off;
//   - shared memory + UDPv4 white-listed to 127.0.0.1 (user data over shared memory only,
//     discovery over UDP loopback);
//   - initial peer 127.0.0.1 (unicast discovery, no multicast locator announced);
//   - domain id configurable.
// A real network is opted into only with an explicit Fast DDS XML profile file
// (`--dds-profile FILE.xml`), whose default participant profile is then used as is.
#include <cstdint>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace swarm_dds {

struct ParticipantOptions {
  std::string name = "swarm";
  int domain_id = 0;         ///< DDS domain; also settable with SWARM_DDS_DOMAIN
  std::string profile_file;  ///< empty: loopback-only default; else XML profile file
  /// Highest participant index a peer probes on 127.0.0.1 (Fast DDS defaults to 4, too few
  /// for a swarm of flight nodes on one host).
  std::uint32_t max_peers = 100;
};

/// Creates a participant as described above. Throws std::runtime_error with a one-line
/// reason (bad profile file, creation failure). Delete it with destroyParticipant().
eprosima::fastdds::dds::DomainParticipant* createParticipant(const ParticipantOptions& opts);

/// Deletes every entity the participant contains, then the participant itself.
void destroyParticipant(eprosima::fastdds::dds::DomainParticipant* participant);

/// Domain id from the environment (SWARM_DDS_DOMAIN) or `fallback`. Tests use it to keep
/// concurrent runs apart.
int domainFromEnv(int fallback = 0);

}  // namespace swarm_dds
