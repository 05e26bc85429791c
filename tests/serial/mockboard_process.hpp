#pragma once
// Test helper: runs the real ik6r-mockboard as a child process (pty or TCP), reads the path it
// prints, talks to its control socket, and reads its record file. Kills the child on scope exit.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace ik6r::dxl::test {

inline std::string makeTempDir() {
  char tmpl[] = "/tmp/ik6r-serial-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (dir == nullptr) throw std::runtime_error("mkdtemp failed");
  return dir;
}

// Removes a temp dir made by makeTempDir and the files the mock board leaves in it.
inline void removeTempDir(const std::string& dir) {
  for (const char* name : {"/control.sock", "/record.jsonl", "/bus", "/bus.tmp", "/port", "/port.tmp"})
    ::unlink((dir + name).c_str());
  ::rmdir(dir.c_str());
}

struct ScopedTempDir {
  std::string path = makeTempDir();
  ~ScopedTempDir() { removeTempDir(path); }
};

// Polls `condition` until it holds or `timeout` passes (no fixed sleeps in tests).
inline bool waitUntil(const std::function<bool()>& condition,
                      std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return condition();
}

struct ProcessResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the mock board to completion (for --help and bad-flag checks), with a deadline.
inline ProcessResult runToEnd(const std::vector<std::string>& args, std::chrono::milliseconds timeout) {
  int out_pipe[2], err_pipe[2];
  if (::pipe(out_pipe) != 0 || ::pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(IK6R_MOCKBOARD_PATH));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(IK6R_MOCKBOARD_PATH, argv.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  ProcessResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  while (open_fds > 0 && std::chrono::steady_clock::now() < deadline) {
    if (::poll(fds, 2, 50) <= 0) continue;
    for (auto& p : fds) {
      if (p.fd < 0 || !(p.revents & (POLLIN | POLLHUP))) continue;
      char buf[4096];
      const ssize_t n = ::read(p.fd, buf, sizeof buf);
      if (n <= 0) {
        ::close(p.fd);
        p.fd = -1;
        --open_fds;
      } else {
        (p.fd == out_pipe[0] ? result.out : result.err).append(buf, std::size_t(n));
      }
    }
  }
  for (auto& p : fds)
    if (p.fd >= 0) ::close(p.fd);
  int status = 0;
  if (open_fds > 0) ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

class MockBoardProcess {
 public:
  // `extra` are additional flags; by default a pty with a control socket, a record file and a
  // stable --link symlink in a fresh temp dir.
  explicit MockBoardProcess(std::vector<std::string> extra = {}, bool tcp = false, std::string dir = "")
      : owns_dir_(dir.empty()), dir_(dir.empty() ? makeTempDir() : std::move(dir)), tcp_(tcp), extra_(std::move(extra)) {
    control_ = dir_ + "/control.sock";
    record_ = dir_ + "/record.jsonl";
    link_ = dir_ + "/bus";
    start();
  }
  ~MockBoardProcess() {
    kill(SIGKILL);
    if (owns_dir_) removeTempDir(dir_);
  }
  MockBoardProcess(const MockBoardProcess&) = delete;
  MockBoardProcess& operator=(const MockBoardProcess&) = delete;

  // Starts (again, after kill()) with the same files: the record file is appended to.
  void start() {
    int out_pipe[2];
    if (::pipe(out_pipe) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> args = {IK6R_MOCKBOARD_PATH, "--control", control_, "--record", record_, "--quiet"};
    if (tcp_) {
      args.insert(args.end(), {"--listen", "tcp://127.0.0.1:" + std::to_string(tcp_port_)});
    } else {
      args.insert(args.end(), {"--pty", "--link", link_});
    }
    args.insert(args.end(), extra_.begin(), extra_.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive a crashed test
      ::dup2(out_pipe[1], 1);
      ::close(out_pipe[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(IK6R_MOCKBOARD_PATH, argv.data());
      ::_exit(127);
    }
    ::close(out_pipe[1]);
    stdout_fd_ = out_pipe[0];
    endpoint_ = readLine(std::chrono::milliseconds(20000));
    if (endpoint_.empty()) throw std::runtime_error("ik6r-mockboard printed no endpoint");
    if (tcp_ && tcp_port_ == 0) tcp_port_ = std::stoi(endpoint_.substr(endpoint_.rfind(':') + 1));
  }

  void kill(int signal) {
    if (pid_ > 0) {
      ::kill(pid_, signal);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      last_exit_ = status;
      pid_ = -1;
    }
    if (stdout_fd_ >= 0) ::close(stdout_fd_);
    stdout_fd_ = -1;
  }
  int lastExitStatus() const { return last_exit_; }

  // One line from the child's stdout (the endpoint first, then one per 'plug').
  std::string readLine(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::size_t nl = out_buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = out_buffer_.substr(0, nl);
        out_buffer_.erase(0, nl + 1);
        return line;
      }
      pollfd p{stdout_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char buf[512];
      const ssize_t n = ::read(stdout_fd_, buf, sizeof buf);
      if (n <= 0) break;
      out_buffer_.append(buf, std::size_t(n));
    }
    return {};
  }

  // One command on the control socket, one reply line back.
  std::string control(const std::string& command) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, control_.c_str(), sizeof addr.sun_path - 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd);
      return "error cannot connect to control socket";
    }
    const std::string line = command + "\n";
    if (::send(fd, line.data(), line.size(), MSG_NOSIGNAL) != ssize_t(line.size())) {
      ::close(fd);
      return "error send failed";
    }
    std::string reply;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (reply.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n <= 0) break;
      reply.append(buf, std::size_t(n));
    }
    ::close(fd);
    if (!reply.empty() && reply.back() == '\n') reply.pop_back();
    return reply;
  }

  std::vector<std::string> recordLines() const {
    std::ifstream in(record_);
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) lines.push_back(line);
    return lines;
  }

  const std::string& endpoint() const { return endpoint_; }  // pty slave path or tcp://...
  const std::string& link() const { return link_; }          // stable symlink to the slave
  const std::string& dir() const { return dir_; }
  std::string port() const { return tcp_ ? endpoint_ : link_; }

 private:
  bool owns_dir_;  // made here: removed on destruction
  std::string dir_, control_, record_, link_;
  bool tcp_;
  int tcp_port_ = 0;
  std::vector<std::string> extra_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int last_exit_ = 0;
  std::string out_buffer_;
  std::string endpoint_;
};

// Tiny accessors for the flat JSON the mock prints (numbers, bools, arrays of them).
inline std::string jsonField(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const std::size_t at = json.find(tag);
  if (at == std::string::npos) return {};
  std::size_t start = at + tag.size();
  std::size_t end = start;
  if (json[start] == '[' || json[start] == '{') {
    const char close = json[start] == '[' ? ']' : '}';
    end = json.find(close, start) + 1;
  } else {
    while (end < json.size() && json[end] != ',' && json[end] != '}') ++end;
  }
  return json.substr(start, end - start);
}

inline std::vector<double> jsonNumbers(const std::string& text) {
  std::vector<double> out;
  std::string cleaned;
  for (char c : text) cleaned += (c == '[' || c == ']' || c == '{' || c == '}' || c == ',') ? ' ' : c;
  std::istringstream in(cleaned);
  std::string token;
  while (in >> token) {
    const std::size_t colon = token.find(':');
    if (colon != std::string::npos) token = token.substr(colon + 1);
    if (token == "true") out.push_back(1);
    else if (token == "false") out.push_back(0);
    else out.push_back(std::stod(token));
  }
  return out;
}

}  // namespace ik6r::dxl::test
