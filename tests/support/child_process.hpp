#pragma once
// The one child process of the tests and benchmarks: fork/exec with stdin on /dev/null, stdout
// on a pipe (WaitForLine) or in a file, stderr in a file (or stdout and stderr in one log);
// SIGKILLed and reaped when the object goes away, and SIGKILLed when the test process dies
// (PR_SET_PDEATHSIG), so nothing outlives a run, whatever fails.
//
// Create it from the thread that outlives it (PR_SET_PDEATHSIG fires when the creating thread
// ends): the test's main thread.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <sys/prctl.h>
#include <sys/wait.h>

#include "temp_dir.hpp"

namespace ldst::testing {

class ChildProcess {
 public:
  /// stdout and stderr both in `log_path` (truncated first).
  ChildProcess(std::string binary, std::vector<std::string> args, const std::string& log_path)
      : ChildProcess(std::move(binary), std::move(args), log_path, log_path, false, false) {}
  /// stdout in `<name>.stdout`, stderr in `<name>.stderr` of `dir` (truncated first).
  ChildProcess(std::string binary, std::vector<std::string> args, const TempDir& dir,
               const std::string& name)
      : ChildProcess(std::move(binary), std::move(args), dir.File(name + ".stdout"),
                     dir.File(name + ".stderr"), false, false) {}
  /// stdout on a pipe (read with WaitForLine) or appended to `<log_prefix>.stdout`, stderr
  /// appended to `<log_prefix>.stderr` (a restart with the same prefix keeps both logs). nullptr
  /// when the process could not be started.
  static std::unique_ptr<ChildProcess> Start(std::string binary, std::vector<std::string> args,
                                             const std::filesystem::path& log_prefix,
                                             bool pipe_stdout) {
    std::unique_ptr<ChildProcess> child(
        new ChildProcess(std::move(binary), std::move(args), log_prefix.string() + ".stdout",
                         log_prefix.string() + ".stderr", pipe_stdout, true));
    if (!child->started()) return nullptr;
    return child;
  }

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    Kill();
    if (out_fd_ >= 0) ::close(out_fd_);
  }

  bool started() const { return spawn_error_.empty(); }
  /// Why the process could not be started ("" when it was).
  const std::string& spawn_error() const { return spawn_error_; }
  pid_t pid() const { return pid_; }
  /// The binary's file name.
  const std::string& name() const { return name_; }

  /// What the process wrote to stderr (and to stdout, when they share one log) so far.
  std::string Stderr() const { return ReadAll(err_path_); }
  /// What the process wrote to stdout so far (its stdout file; "" when stdout is a pipe).
  std::string Stdout() const { return pipe_stdout_ ? "" : ReadAll(out_path_); }

  /// True while the process has not exited (reaps it when it has).
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      Record(status);
      return false;
    }
    return r == 0;
  }

  bool Signal(int signo) const { return pid_ > 0 && ::kill(pid_, signo) == 0; }

  /// Waits for the exit: its exit code, 128 + the signal if one killed it; nullopt if it still
  /// runs after `timeout` (or never started).
  std::optional<int> WaitExit(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (exit_code_ < 0) return std::nullopt;
    return exit_code_;
  }
  /// WaitExit, -1 for nullopt.
  int Wait(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    return WaitExit(timeout).value_or(-1);
  }

  /// Sends `sig` and waits (see Wait); SIGKILL (and -1) if it does not exit within `timeout`.
  int Stop(int sig = SIGTERM, std::chrono::milliseconds timeout = std::chrono::seconds(15)) {
    if (!running()) return exit_code_;
    ::kill(pid_, sig);
    const int code = Wait(timeout);
    if (code == -1) Kill();
    return code;
  }

  /// SIGKILL and reap, if still running.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    if (::waitpid(pid_, &status, 0) == pid_) Record(status);
    pid_ = -1;
  }

  /// The first stdout line (pipe) starting with `prefix`, or "" on timeout / end of output.
  std::string WaitForLine(std::string_view prefix, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      for (std::size_t nl; (nl = buffer_.find('\n')) != std::string::npos;) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        if (line.rfind(prefix, 0) == 0) return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || out_fd_ < 0) return "";
      pollfd p{out_fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(out_fd_, chunk, sizeof chunk);
      if (n == 0) return "";  // EOF: the process exited
      if (n > 0) buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// The first line of Stderr() containing `text`, waiting up to `timeout`.
  std::optional<std::string> WaitForLog(
      const std::string& text, std::chrono::milliseconds timeout = std::chrono::seconds(20)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::istringstream lines(Stderr());
      for (std::string line; std::getline(lines, line);) {
        if (line.find(text) != std::string::npos) return line;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// Waits until a "writers_matched" log line (service/matched_writers.hpp) counts at least one
  /// writer for each of `fields`: from then on, what those writers publish reaches the service.
  bool WaitForWritersMatched(std::initializer_list<const char*> fields,
                             std::chrono::milliseconds timeout = std::chrono::seconds(20)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::istringstream lines(Stderr());
      for (std::string line; std::getline(lines, line);) {
        if (line.find("\"event\":\"writers_matched\"") == std::string::npos) continue;
        bool all = true;
        for (const char* field : fields) {
          const std::string key = std::string("\"") + field + "\":";
          const auto at = line.find(key);
          all = all && at != std::string::npos &&
                std::strtol(line.c_str() + at + key.size(), nullptr, 10) >= 1;
        }
        if (all) return true;
      }
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

 private:
  ChildProcess(std::string binary, std::vector<std::string> args, std::string out_path,
               std::string err_path, bool pipe_stdout, bool append)
      : out_path_(std::move(out_path)),
        err_path_(std::move(err_path)),
        name_(std::filesystem::path(binary).filename().string()),
        pipe_stdout_(pipe_stdout) {
    args.insert(args.begin(), binary);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (::access(binary.c_str(), X_OK) != 0) {
      spawn_error_ = binary + ": not executable";
      return;
    }
    const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (append ? 0 : O_TRUNC);
    int out_pipe[2] = {-1, -1};
    const int err_fd = ::open(err_path_.c_str(), flags, 0644);
    const int out_fd = pipe_stdout              ? -1
                       : out_path_ == err_path_ ? err_fd
                                                : ::open(out_path_.c_str(), flags, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (err_fd < 0 || (!pipe_stdout && out_fd < 0) || null_fd < 0) {
      spawn_error_ = "cannot open " + out_path_ + ", " + err_path_ + " or /dev/null";
    } else if (pipe_stdout && ::pipe2(out_pipe, O_CLOEXEC) != 0) {
      spawn_error_ = std::string("pipe: ") + std::strerror(errno);
    } else {
      const pid_t parent = ::getpid();
      pid_ = ::fork();
      if (pid_ == 0) {
        // Only async-signal-safe calls until execv (dup2 clears O_CLOEXEC on the copies).
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(127);
        ::dup2(pipe_stdout ? out_pipe[1] : out_fd, STDOUT_FILENO);
        ::dup2(err_fd, STDERR_FILENO);
        ::dup2(null_fd, STDIN_FILENO);
        ::execv(argv[0], argv.data());
        ::_exit(127);
      }
      if (pid_ < 0) spawn_error_ = std::string("fork: ") + std::strerror(errno);
    }
    if (out_pipe[1] >= 0) ::close(out_pipe[1]);
    if (out_pipe[0] >= 0) {
      out_fd_ = out_pipe[0];
      ::fcntl(out_fd_, F_SETFL, O_NONBLOCK);
    }
    if (out_fd >= 0 && out_fd != err_fd) ::close(out_fd);
    if (err_fd >= 0) ::close(err_fd);
    if (null_fd >= 0) ::close(null_fd);
  }

  static std::string ReadAll(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  void Record(int status) {
    pid_ = -1;
    exit_code_ = WIFEXITED(status)     ? WEXITSTATUS(status)
                 : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                       : -1;
  }

  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string out_path_, err_path_, name_, buffer_, spawn_error_;
  bool pipe_stdout_ = false;
  int exit_code_ = -1;
};

}  // namespace ldst::testing
