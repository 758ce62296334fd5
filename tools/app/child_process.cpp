#include "swarm_app/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace swarm_tools {

ChildProcess::ChildProcess(std::string name, std::vector<std::string> argv,
                           const std::string& log_path, bool ready_pipe)
    : name_(std::move(name)), log_path_(log_path) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess: empty argv");
  const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write log " + log_path);
  int pipe_fds[2] = {-1, -1};
  if (ready_pipe && ::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot create the readiness pipe for " + name_);
  }
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fd);
    if (ready_pipe) {
      ::close(pipe_fds[0]);
      ::close(pipe_fds[1]);
    }
    throw std::runtime_error("fork failed for " + name_);
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    // If the runner dies without cleaning up (SIGKILL), the child goes too.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    if (ready_pipe) {
      if (pipe_fds[1] == kReadyFd) {
        ::fcntl(kReadyFd, F_SETFD, 0);  // already there: keep it across exec
      } else {
        ::dup2(pipe_fds[1], kReadyFd);  // the copy has no FD_CLOEXEC
      }
    }
    // Nothing else the parent holds open (a test runner's pipes, sockets) leaks into the
    // program: it gets stdin, stdout, stderr and, with ready_pipe, its readiness fd.
    ::close_range(ready_pipe ? kReadyFd + 1 : kReadyFd, ~0U, 0);
    ::execv(args[0], args.data());
    const std::string msg = "cannot execute " + std::string(args[0]) + "\n";
    (void)!::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // also from the parent: no race with signal() below
  ::close(fd);
  if (ready_pipe) {
    ::close(pipe_fds[1]);
    ready_fd_ = pipe_fds[0];
    ::fcntl(ready_fd_, F_SETFL, ::fcntl(ready_fd_, F_GETFL) | O_NONBLOCK);
  }
}

ChildProcess::~ChildProcess() {
  stop(500);
  if (ready_fd_ >= 0) ::close(ready_fd_);
}

bool writeReadyLine(int fd, const std::string& line) {
  const std::string text = line + "\n";
  return ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
}

const std::vector<std::string>& ChildProcess::readyLines() {
  constexpr std::size_t kMaxLines = 64, kMaxLine = 4096;
  if (ready_fd_ < 0) return ready_lines_;
  char buf[256];
  for (;;) {
    const ssize_t n = ::read(ready_fd_, buf, sizeof buf);
    if (n <= 0) break;  // nothing more now (EAGAIN), or the child closed it (0)
    for (ssize_t i = 0; i < n; ++i) {
      if (buf[i] != '\n') {
        if (ready_buf_.size() < kMaxLine) ready_buf_ += buf[i];
      } else {
        if (ready_lines_.size() < kMaxLines) ready_lines_.push_back(ready_buf_);
        if (ready_buf_ == kReadyLine) ready_ = true;
        ready_buf_.clear();
      }
    }
  }
  return ready_lines_;
}

bool ChildProcess::ready() {
  if (!ready_) readyLines();
  return ready_;
}

bool ChildProcess::running() {
  if (pid_ <= 0 || exit_code_ >= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) {
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status)
                                   : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255);
  } else {
    exit_code_ = 255;  // lost track of it
  }
  return false;
}

void ChildProcess::signal(int sig) {
  if (running()) ::kill(-pid_, sig);
}

bool ChildProcess::waitExit(int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (running()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void ChildProcess::stop(int grace_ms) {
  if (!running()) return;
  ::kill(-pid_, SIGTERM);
  if (!waitExit(grace_ms)) {
    ::kill(-pid_, SIGKILL);
    waitExit(2000);
  }
}

std::string ChildProcess::lastLogLine() const {
  std::ifstream f(log_path_);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

}  // namespace swarm_tools
