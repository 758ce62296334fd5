#include "swarm_dds/shm_sweep.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <ctime>
#include <string>
#include <vector>

namespace swarm_dds {

namespace {

constexpr char kSegmentPrefix[] = "fastrtps_";
constexpr char kPortPrefix[] = "fastrtps_port";
constexpr char kLockSuffix[] = "_el";
constexpr std::uint64_t kFirstOwnPort = 65536;  // participant_factory.cpp's numbering

bool startsWith(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

bool allOf(const std::string& s, std::size_t from, bool (*pred)(char)) {
  if (from >= s.size()) return false;
  for (std::size_t i = from; i < s.size(); ++i) {
    if (!pred(s[i])) return false;
  }
  return true;
}
bool isHex(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

// Seconds since the file was last modified; negative if it does not exist.
double ageOf(const std::string& path, std::time_t now) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1.0;
  return std::difftime(now, st.st_mtime);
}

// True when nobody holds the lock file's flock: its owner is gone.
bool lockIsFree(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  if (free) ::flock(fd, LOCK_UN);
  ::close(fd);
  return free;
}

bool processGone(std::uint64_t pid) {
  if (pid == 0 || pid > 0x7FFFFFFFu) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

int removeAll(const std::vector<std::string>& paths) {
  int n = 0;
  for (const std::string& p : paths) n += ::unlink(p.c_str()) == 0 ? 1 : 0;
  return n;
}

}  // namespace

ShmSweepResult sweepStaleSharedMemory(const std::string& dir, double min_age_s) {
  ShmSweepResult r;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return r;
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) names.emplace_back(e->d_name);
  ::closedir(d);
  const std::time_t now = std::time(nullptr);
  const auto old = [&](const std::string& path) { return ageOf(path, now) >= min_age_s; };

  for (const std::string& name : names) {
    const std::string path = dir + "/" + name;
    if (startsWith(name, kPortPrefix)) {
      // fastrtps_port<N>: the port itself (its _el and sem.*_mutex go with it).
      const std::size_t digits = sizeof(kPortPrefix) - 1;
      if (!allOf(name, digits, isDigit) || name.size() - digits > 12) continue;
      const std::uint64_t port = std::stoull(name.substr(digits));
      if (port < kFirstOwnPort || !old(path)) continue;
      if (!processGone((port - kFirstOwnPort) >> 8)) continue;
      // A listener holds the port's lock file: alive after all (a pid of another pid
      // namespace sharing this /dev/shm, say).
      const std::string lock = path + kLockSuffix;
      if (ageOf(lock, now) >= 0.0 && !lockIsFree(lock)) continue;
      const int n = removeAll({path, lock, dir + "/sem." + name + "_mutex"});
      if (n > 0) {
        ++r.ports;
        r.files += n;
      }
    } else if (startsWith(name, kSegmentPrefix)) {
      // fastrtps_<16 hex>: a participant's segment, alive while its _el is locked.
      const std::size_t hex = sizeof(kSegmentPrefix) - 1;
      if (name.size() != hex + 16 || !allOf(name, hex, isHex)) continue;
      const std::string lock = path + kLockSuffix;
      if (!old(path) || !old(lock) || !lockIsFree(lock)) continue;
      const int n = removeAll({path, lock});
      if (n > 0) {
        ++r.segments;
        r.files += n;
      }
    }
  }
  return r;
}

}  // namespace swarm_dds
