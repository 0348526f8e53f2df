// Helpers of the service tests: `stfx run` as a child process with its own
// environment (NOTIFY_SOCKET, WATCHDOG_USEC, ...), its output read as it
// comes, signals sent to it, its exit waited for with a deadline; and a
// datagram socket standing in for systemd's notify socket.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace stfx::test {

using Steady = std::chrono::steady_clock;

inline double seconds_since(Steady::time_point start) {
  return std::chrono::duration<double>(Steady::now() - start).count();
}

class Child {
 public:
  // argv[0] is the program; `env` entries "NAME=VALUE" are added to (or
  // replace those of) this process's environment; `cwd` empty: this one.
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env, const std::string& cwd = "") {
    int pipe_fds[2];
    if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return;
    std::vector<std::string> environment;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry = *e;
      bool replaced = false;
      for (const std::string& added : env) {
        if (entry.substr(0, entry.find('=') + 1) == added.substr(0, added.find('=') + 1)) replaced = true;
      }
      if (!replaced) environment.push_back(entry);
    }
    for (const std::string& added : env) environment.push_back(added);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::vector<char*> envp;
    for (const std::string& e : environment) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(pipe_fds[1], STDOUT_FILENO);
      ::dup2(pipe_fds[1], STDERR_FILENO);
      if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
      ::execve(args[0], args.data(), envp.data());
      ::_exit(127);
    }
    ::close(pipe_fds[1]);
    out_ = pipe_fds[0];
    ::fcntl(out_, F_SETFL, O_NONBLOCK);
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }

  // Reads what is there; waits up to `ms` for more.
  void pump(int ms) {
    pollfd p{out_, POLLIN, 0};
    if (::poll(&p, 1, ms) <= 0) return;
    char buffer[4096];
    ssize_t n = 0;
    while ((n = ::read(out_, buffer, sizeof buffer)) > 0) output_.append(buffer, static_cast<std::size_t>(n));
  }
  // Waits until the output contains `text`; false after `seconds`.
  bool wait_for_output(const std::string& text, double seconds) {
    const auto start = Steady::now();
    while (output_.find(text) == std::string::npos) {
      if (seconds_since(start) > seconds) return false;
      pump(20);
    }
    return true;
  }
  // The exit code (128 + signal when killed by one), or -1 when it has not
  // exited within `seconds`.
  int wait_exit(double seconds) {
    const auto start = Steady::now();
    while (true) {
      int status = 0;
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        exited_ = true;
        pump(0);
        pump(0);
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (seconds_since(start) > seconds) return -1;
      pump(10);
    }
  }
  [[nodiscard]] const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  bool exited_ = false;
  std::string output_;
};

// An AF_UNIX datagram socket at `path`, as systemd's $NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    ::unlink(path.c_str());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~NotifySocket() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  [[nodiscard]] bool bound() const { return bound_; }

  struct Message {
    double at = 0.0;  // seconds since `since`
    std::string text;
  };
  // Every datagram that arrives within `ms`.
  void collect(int ms, Steady::time_point since, std::vector<Message>& into) const {
    const auto end = Steady::now() + std::chrono::milliseconds(ms);
    while (Steady::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Steady::now()).count();
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left > 0 ? left : 0)) <= 0) continue;
      char buffer[4096];
      ssize_t n = 0;
      while ((n = ::recv(fd_, buffer, sizeof buffer, 0)) > 0) {
        into.push_back({seconds_since(since), std::string(buffer, static_cast<std::size_t>(n))});
      }
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

}  // namespace stfx::test
