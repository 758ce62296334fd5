#pragma once
// ChildProcess: a program started with its output (stdout and stderr) in a log file. Every
// child gets its own process group so that stopping it also stops anything it started, and
// dies with its parent. The one way the project starts programs: the mission runner, the
// tests and the benchmarks (library swarm_process).
#include <sys/types.h>

#include <string>
#include <vector>

namespace swarm_tools {

// The child's end of the readiness pipe (ready_pipe): a program that supports it takes
// `--ready-fd 3` and writes the line kReadyLine there once it can do its work. swarm_view
// first writes kListeningPrefix + where to watch, once its server listens
// (docs/design.md#readiness-handshake).
constexpr int kReadyFd = 3;
constexpr const char* kReadyLine = "ready";
constexpr const char* kListeningPrefix = "listening ";

/// Writes `line` and a newline to a readiness fd; false (errno set) if it could not.
bool writeReadyLine(int fd, const std::string& line);

class ChildProcess {
 public:
  /// ready_pipe: the child gets the write end of a pipe as fd kReadyFd, read by ready().
  ChildProcess(std::string name, std::vector<std::string> argv, const std::string& log_path,
               bool ready_pipe = false);
  ~ChildProcess();  // stops the child if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// True while running; reaps it (and records the exit code) once it has exited.
  bool running();
  /// Exit code once it exited normally, 128+signal when killed, -1 while running.
  int exitCode() const { return exit_code_; }
  /// SIGTERM, then SIGKILL after `grace_ms`. Safe to call repeatedly.
  void stop(int grace_ms = 2000);
  /// Sends a signal to the child's process group now.
  void signal(int sig);
  /// Waits up to `timeout_ms` for the child to exit by itself; true if it did.
  bool waitExit(int timeout_ms);
  const std::string& name() const { return name_; }
  const std::string& logPath() const { return log_path_; }
  pid_t pid() const { return pid_; }
  /// The last non-empty line of its log (for one-line failure reasons).
  std::string lastLogLine() const;
  /// With ready_pipe: true once the child wrote the line "ready" to its readiness pipe
  /// (latched; never blocks). Without: false.
  bool ready();
  /// With ready_pipe: every whole line the child wrote to its readiness pipe so far (the
  /// first 64; never blocks). Without: none.
  const std::vector<std::string>& readyLines();

 private:
  std::string name_;
  std::string log_path_;
  pid_t pid_ = -1;
  int exit_code_ = -1;
  int ready_fd_ = -1;  // the parent's (read) end of the readiness pipe
  bool ready_ = false;
  std::string ready_buf_;                 // the line arriving on it
  std::vector<std::string> ready_lines_;  // the whole lines that arrived
};

}  // namespace swarm_tools
