#include "mockboard_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <sstream>
#include <utility>

#include "ik6r/dxl/control_table.hpp"
#include "ik6r/dxl/packet_parser.hpp"
#include "ik6r/dxl/transport.hpp"

namespace ik6r::mockboard {
namespace {

using Clock = std::chrono::steady_clock;
using namespace ik6r::dxl;

int g_signal_pipe[2] = {-1, -1};

extern "C" void onSignal(int) {
  const char byte = 1;
  const ssize_t ignored = ::write(g_signal_pipe[1], &byte, 1);
  (void)ignored;
}

void setNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

struct PendingReply {
  Clock::time_point due;
  std::vector<std::uint8_t> bytes;
};

class Server {
 public:
  Server(const Options& o, const JointMotors& joints, const std::vector<SimMotorSetup>& motors)
      : options_(o), joints_(joints), sim_(motors, o.seed), start_(Clock::now()), last_advance_(start_) {
    sim_.faults().drop_replies = o.drop;
    sim_.faults().corrupt_replies = o.corrupt;
    latency_ms_ = o.latency_ms;
    wire_baud_ = o.wire_baud;
  }

  ~Server() {
    closeBus();
    removeLink();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    if (control_fd_ >= 0) {
      ::close(control_fd_);
      ::unlink(options_.control_path.c_str());
    }
    for (auto& c : control_clients_) ::close(c.fd);
    if (record_ != nullptr) std::fclose(record_);
  }

  PortStatus start() {
    if (!options_.record_path.empty()) {
      record_ = std::fopen(options_.record_path.c_str(), "a");
      if (record_ == nullptr)
        return PortStatus::fail(PortCode::open_failed,
                                "cannot open record file " + options_.record_path + ": " + std::strerror(errno));
    }
    for (int id : options_.faulted_ids) {
      SimMotor* m = sim_.motor(static_cast<std::uint8_t>(id));
      if (m == nullptr) return PortStatus::fail(PortCode::bad_config, "--fault: no motor with id " + std::to_string(id));
      m->raiseHardwareError(pro::kErrorOverload);
    }
    if (!options_.control_path.empty())
      if (PortStatus s = openControl(); !s.ok()) return s;
    if (PortStatus s = plug(); !s.ok()) return s;
    std::printf("%s\n", endpoint_.c_str());
    std::fflush(stdout);
    log("serving " + endpoint_ + " (session nonce " + std::to_string(options_.nonce) + " in Model Information)");
    return {};
  }

  void run() {
    std::vector<pollfd> fds;
    while (!stop_) {
      fds.clear();
      fds.push_back({g_signal_pipe[0], POLLIN, 0});
      if (bus_fd_ >= 0) fds.push_back({bus_fd_, POLLIN, 0});
      if (listen_fd_ >= 0) fds.push_back({listen_fd_, POLLIN, 0});
      if (control_fd_ >= 0) fds.push_back({control_fd_, POLLIN, 0});
      for (const auto& c : control_clients_) fds.push_back({c.fd, POLLIN, 0});
      // ppoll, not poll: replies are due at sub-millisecond points (return delay, the wire-time
      // model's byte times), met without spinning and without rounding up to a millisecond.
      timespec timeout{};
      timespec* wait_for = nullptr;
      if (!pending_.empty()) {
        const auto wait = std::max(pending_.front().due - Clock::now(), Clock::duration::zero());
        const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count();
        timeout.tv_sec = time_t(ns / 1000000000);
        timeout.tv_nsec = long(ns % 1000000000);
        wait_for = &timeout;
      }
      const int r = ::ppoll(fds.data(), fds.size(), wait_for, nullptr);
      if (r < 0 && errno != EINTR) {
        log(std::string("poll: ") + std::strerror(errno));
        return;
      }
      flushDueReplies();
      if (r <= 0) continue;
      const std::vector<pollfd> ready = fds;
      for (const pollfd& p : ready) {
        if (p.revents == 0) continue;
        if (p.fd == g_signal_pipe[0]) {
          stop_ = true;
        } else if (p.fd == bus_fd_) {
          onBusReadable(p.revents);
        } else if (p.fd == listen_fd_) {
          onAccept();
        } else if (p.fd == control_fd_) {
          onControlAccept();
        } else {
          onControlReadable(p.fd);
        }
      }
      flushDueReplies();
    }
    log("stopping");
  }

 private:
  struct ControlClient {
    int fd;
    std::string buffer;
  };

  void log(const std::string& line) const {
    if (!options_.quiet) std::fprintf(stderr, "ik6r-mockboard: %s\n", line.c_str());
  }

  double now_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  void advance() {
    const auto now = Clock::now();
    sim_.advance(std::chrono::duration<double>(now - last_advance_).count());
    last_advance_ = now;
  }

  // --- bus endpoint ------------------------------------------------------------------------

  PortStatus plug() {
    if (options_.use_pty) return openPty();
    return openListener();
  }

  // open_failed with errno's text, closing `fd` (when open) only after the message is written.
  static PortStatus openFailed(int fd, std::string message) {
    if (fd >= 0) ::close(fd);
    return PortStatus::fail(PortCode::open_failed, std::move(message));
  }

  PortStatus openPty() {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0)
      return openFailed(master, std::string("cannot create a pty: ") + std::strerror(errno));
    char name[128];
    if (::ptsname_r(master, name, sizeof name) != 0) return openFailed(master, std::string("ptsname: ") + std::strerror(errno));
    // Hold the slave open ourselves: the master then never reads EIO or polls POLLHUP while
    // no driver is attached, and the line discipline settings below persist across reopens.
    const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave < 0) return openFailed(master, std::string("cannot open ") + name + ": " + std::strerror(errno));
    struct termios tio {};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);  // no echo, no line editing: bytes pass through untouched
    ::tcsetattr(slave, TCSANOW, &tio);
    setNonBlocking(master);
    bus_fd_ = master;
    held_slave_fd_ = slave;
    endpoint_ = name;
    if (!options_.link_path.empty()) {
      const std::string tmp = options_.link_path + ".tmp";
      ::unlink(tmp.c_str());
      if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), options_.link_path.c_str()) != 0)
        return openFailed(-1, "cannot link " + options_.link_path + ": " + std::strerror(errno));
    }
    return {};
  }

  PortStatus openListener() {
    std::string host, port;
    if (!parseTcpUrl(options_.listen_url, host, port).ok())
      return PortStatus::fail(PortCode::bad_url, "bad --listen url '" + options_.listen_url + "' (expected tcp://host:port)");
    if (bound_port_ != 0) port = std::to_string(bound_port_);  // re-plug: same port as before
    struct addrinfo hints {};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE;
    struct addrinfo* found = nullptr;
    if (int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found); rc != 0)
      return openFailed(-1, "cannot resolve " + host + ": " + gai_strerror(rc));
    int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
    const int one = 1;
    if (fd >= 0) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd < 0 || ::bind(fd, found->ai_addr, found->ai_addrlen) != 0 || ::listen(fd, 4) != 0) {
      PortStatus failed = openFailed(fd, "cannot listen on " + options_.listen_url + ": " + std::strerror(errno));
      ::freeaddrinfo(found);
      return failed;
    }
    ::freeaddrinfo(found);
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    bound_port_ = addr.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port)
                                             : ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
    listen_fd_ = fd;
    endpoint_ = "tcp://" + host + ":" + std::to_string(bound_port_);
    return {};
  }

  // Like udev removing /dev/serial/by-id/... when the adapter goes: a stale link must not lead
  // a reconnecting driver to whatever pty reuses the old number. Only while it is still ours: a
  // board started later with the same --link has replaced it, and keeps it.
  void removeLink() {
    if (!options_.use_pty || options_.link_path.empty()) return;
    char target[PATH_MAX];
    const ssize_t n = ::readlink(options_.link_path.c_str(), target, sizeof target - 1);
    if (n > 0 && std::string(target, std::size_t(n)) == endpoint_) ::unlink(options_.link_path.c_str());
  }

  void closeBus() {
    if (bus_fd_ >= 0) ::close(bus_fd_);
    if (held_slave_fd_ >= 0) ::close(held_slave_fd_);
    bus_fd_ = held_slave_fd_ = -1;
    parser_.clear();
    pending_.clear();
    wire_free_ = Clock::time_point{};  // what was on the old wire is gone with it
  }

  void unplug() {
    closeBus();
    removeLink();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    listen_fd_ = -1;
    plugged_ = false;
    log("unplugged");
  }

  void onAccept() {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    if (bus_fd_ >= 0) log("new client replaces the old one");
    closeBus();
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    bus_fd_ = fd;
    log("client connected");
  }

  void onBusReadable(short revents) {
    std::uint8_t chunk[4096];
    const ssize_t n = ::read(bus_fd_, chunk, sizeof chunk);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      if (!options_.use_pty) {
        log("client disconnected");
        closeBus();
      } else if (revents & (POLLHUP | POLLERR)) {
        // Should not happen while we hold the slave; avoid spinning if it does.
        ::usleep(1000);
      }
      return;
    }
    // Wire-time model: these bytes were on the wire one after the other, after whatever was
    // already there (a request written while statuses are still due waits for the line).
    if (wire_baud_ > 0) wire_free_ = std::max(wire_free_, Clock::now()) + wireTime(std::size_t(n));
    parser_.feed(chunk, static_cast<std::size_t>(n));
    Packet packet;
    for (;;) {
      const ParseResult r = parser_.next(packet);
      if (r == ParseResult::need_more) break;
      if (r != ParseResult::packet) {
        ++bad_instructions_;
        continue;
      }
      if (packet.isStatus()) continue;
      onInstruction(packet);
    }
  }

  void onInstruction(const Packet& packet) {
    advance();
    record(packet);
    if (options_.echo) queue(encode(packet), 0, false);
    replies_.clear();
    sim_.handle(packet, replies_);
    for (SimReply& r : replies_) queue(std::move(r.bytes), r.delay_s, true);
  }

  Clock::duration wireTime(std::size_t bytes) const {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(bytes) * 10.0 / wire_baud_));
  }

  // `delay_s`: the motor's Return Delay Time. `on_wire`: a status a motor sends (an echo is the
  // adapter reading back its own request: it costs no further wire time).
  void queue(std::vector<std::uint8_t> bytes, double delay_s, bool on_wire) {
    const auto now = Clock::now();
    const auto latency = std::chrono::microseconds(long(latency_ms_ * 1000));
    const auto delay = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay_s));
    if (wire_baud_ > 0) {
      // The request has fully arrived at wire_free_; each status starts after the one before
      // it and the motor's return delay, and is readable once its last byte is out.
      auto start = std::max(wire_free_, now) + (pending_.empty() ? latency : Clock::duration::zero());
      if (!on_wire) {
        pending_.push_back({start, std::move(bytes)});
        return;
      }
      start += delay;
      wire_free_ = start + wireTime(bytes.size());
      pending_.push_back({wire_free_, std::move(bytes)});
      return;
    }
    auto due = pending_.empty() ? now + latency : std::max(pending_.back().due, now);
    due += delay;
    pending_.push_back({due, std::move(bytes)});
  }

  void flushDueReplies() {
    if (pending_.empty()) return;
    const auto now = Clock::now();
    std::vector<std::uint8_t> out;
    while (!pending_.empty() && pending_.front().due <= now) {
      out.insert(out.end(), pending_.front().bytes.begin(), pending_.front().bytes.end());
      pending_.pop_front();
    }
    if (out.empty() || bus_fd_ < 0) return;
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = options_.use_pty ? ::write(bus_fd_, out.data() + done, out.size() - done)
                                         : ::send(bus_fd_, out.data() + done, out.size() - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        break;  // nobody reading (buffer full) or gone: a real bus drops it too
      }
    }
  }

  // --- record ------------------------------------------------------------------------------

  const JointMotor* jointOf(std::uint8_t id) const {
    for (const JointMotor& j : joints_)
      if (j.id == id) return &j;
    return nullptr;
  }

  void record(const Packet& p) {
    if (record_ == nullptr) return;
    std::ostringstream line;
    line << "{\"t\":" << number(now_s()) << ",\"inst\":\"" << to_string(p.instruction) << "\",\"id\":" << int(p.id);
    std::string goals, torques;
    auto addGoal = [&](std::uint8_t id, const std::uint8_t* data) {
      const JointMotor* j = jointOf(id);
      if (j == nullptr) return;
      const auto pulses = static_cast<std::int32_t>(readLe32(data));
      goals += (goals.empty() ? "" : ",") + std::string("\"") + std::to_string(id) + "\":" + number(j->toJoint(pulses));
    };
    auto addTorque = [&](std::uint8_t id, std::uint8_t value) {
      torques += (torques.empty() ? "" : ",") + std::string("\"") + std::to_string(id) + "\":" + std::to_string(value);
    };
    // Goal Position and Torque Enable inside a write of [address, address + length).
    auto scan = [&](std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t length) {
      if (address <= pro::kGoalPosition && address + length >= pro::kGoalPosition + 4u)
        addGoal(id, data + (pro::kGoalPosition - address));
      if (address <= pro::kTorqueEnable && address + length > pro::kTorqueEnable)
        addTorque(id, data[pro::kTorqueEnable - address]);
    };
    bool goal = false;
    const auto& q = p.params;
    switch (p.instruction) {
      case Instruction::read:
      case Instruction::sync_read:
        if (q.size() >= 4) line << ",\"addr\":" << readLe16(q.data()) << ",\"len\":" << readLe16(q.data() + 2);
        if (p.instruction == Instruction::sync_read) {
          line << ",\"ids\":[";
          for (std::size_t k = 4; k < q.size(); ++k) line << (k > 4 ? "," : "") << int(q[k]);
          line << "]";
        }
        break;
      case Instruction::write:
        if (q.size() >= 3) {
          const std::uint16_t address = readLe16(q.data());
          line << ",\"addr\":" << address << ",\"len\":" << q.size() - 2;
          goal = touchesGoalPosition(address, q.size() - 2);
          if (p.id == kBroadcastId) {
            for (const JointMotor& j : joints_) scan(j.id, address, q.data() + 2, q.size() - 2);
          } else {
            scan(p.id, address, q.data() + 2, q.size() - 2);
          }
        }
        break;
      case Instruction::sync_write:
        if (q.size() >= 4) {
          const std::uint16_t address = readLe16(q.data());
          const std::uint16_t length = readLe16(q.data() + 2);
          line << ",\"addr\":" << address << ",\"len\":" << length;
          goal = touchesGoalPosition(address, length);
          line << ",\"ids\":[";
          bool first = true;
          for (std::size_t k = 4; length > 0 && k + 1 + length <= q.size(); k += 1u + length) {
            line << (first ? "" : ",") << int(q[k]);
            first = false;
            scan(q[k], address, q.data() + k + 1, length);
          }
          line << "]";
        }
        break;
      default:
        break;
    }
    line << ",\"goal\":" << (goal ? "true" : "false");
    if (!goals.empty()) line << ",\"goal_rad\":{" << goals << "}";
    if (!torques.empty()) line << ",\"torque\":{" << torques << "}";
    line << "}\n";
    const std::string text = line.str();
    std::fwrite(text.data(), 1, text.size(), record_);
    std::fflush(record_);
  }

  // --- control socket ----------------------------------------------------------------------

  PortStatus openControl() {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (options_.control_path.size() >= sizeof addr.sun_path)
      return PortStatus::fail(PortCode::bad_config, "control socket path too long: " + options_.control_path);
    std::memcpy(addr.sun_path, options_.control_path.c_str(), options_.control_path.size() + 1);
    ::unlink(options_.control_path.c_str());
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 8) != 0)
      return openFailed(fd, "cannot listen on control socket " + options_.control_path + ": " + std::strerror(errno));
    control_fd_ = fd;
    return {};
  }

  void onControlAccept() {
    const int fd = ::accept4(control_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    if (control_clients_.size() >= 16) {
      ::close(fd);
      return;
    }
    control_clients_.push_back({fd, {}});
  }

  void onControlReadable(int fd) {
    auto it = control_clients_.begin();
    while (it != control_clients_.end() && it->fd != fd) ++it;
    if (it == control_clients_.end()) return;
    char chunk[1024];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      ::close(fd);
      control_clients_.erase(it);
      return;
    }
    it->buffer.append(chunk, static_cast<std::size_t>(n));
    std::size_t nl;
    while ((nl = it->buffer.find('\n')) != std::string::npos) {
      std::string command = it->buffer.substr(0, nl);
      it->buffer.erase(0, nl + 1);
      if (!command.empty() && command.back() == '\r') command.pop_back();
      const std::string answer = execute(command) + "\n";
      const ssize_t ignored = ::send(fd, answer.data(), answer.size(), MSG_NOSIGNAL);
      (void)ignored;
    }
    if (it->buffer.size() > 4096) {  // a line that never ends: drop the client
      ::close(fd);
      control_clients_.erase(it);
    }
  }

  SimMotor* motorArg(std::istringstream& in, std::string& error) {
    long id = -1;
    if (!(in >> id) || id < 0 || id > 252) {
      error = "error expected a motor id";
      return nullptr;
    }
    SimMotor* m = sim_.motor(static_cast<std::uint8_t>(id));
    if (m == nullptr) error = "error no motor with id " + std::to_string(id);
    return m;
  }

  static bool countArg(std::istringstream& in, long& n) { return static_cast<bool>(in >> n) && n >= 0 && n <= 1000000; }

  std::string execute(const std::string& line) {
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    long n = 0;
    std::string error;
    if (verb == "stats") return stats();
    if (verb == "path") return endpoint_;
    if (verb == "drop" || verb == "corrupt" || verb == "truncate" || verb == "junk") {
      if (!countArg(in, n)) return "error expected a count";
      SimFaults& f = sim_.faults();
      (verb == "drop" ? f.drop_replies : verb == "corrupt" ? f.corrupt_replies
                                         : verb == "truncate" ? f.truncate_replies : f.junk_replies) = int(n);
      return "ok";
    }
    if (verb == "latency") {
      double ms = 0;
      if (!(in >> ms) || !std::isfinite(ms) || ms < 0 || ms > 60000) return "error expected milliseconds (0..60000)";
      latency_ms_ = ms;
      return "ok";
    }
    if (verb == "wire-baud") {
      long baud = -1;
      if (!(in >> baud) || !validWireBaud(baud)) return "error expected 0 (off) or a baud rate 9600..10500000";
      wire_baud_ = int(baud);
      return "ok";
    }
    if (verb == "echo") {
      std::string mode;
      in >> mode;
      if (mode != "on" && mode != "off") return "error expected on or off";
      options_.echo = mode == "on";
      return "ok";
    }
    if (verb == "fault") {
      SimMotor* m = motorArg(in, error);
      if (m == nullptr) return error;
      advance();
      m->raiseHardwareError(pro::kErrorOverload);
      log("fault on motor " + std::to_string(m->id()));
      return "ok";
    }
    if (verb == "reboot") {
      SimMotor* m = motorArg(in, error);
      if (m == nullptr) return error;
      advance();
      m->reboot();
      return "ok";
    }
    if (verb == "unplug") {
      if (plugged_) unplug();
      return "ok";
    }
    if (verb == "plug") {
      if (plugged_) return "ok";
      if (const PortStatus plugged = plug(); !plugged.ok()) return "error " + plugged.message;
      plugged_ = true;
      std::printf("%s\n", endpoint_.c_str());
      std::fflush(stdout);
      log("plugged " + endpoint_);
      return "ok";
    }
    return "error unknown command '" + verb + "' (stats, path, drop N, corrupt N, truncate N, junk N, latency MS, "
           "wire-baud N, echo on|off, fault ID, reboot ID, unplug, plug)";
  }

  std::string stats() {
    advance();
    std::ostringstream s;
    const SimCounters& c = sim_.counters();
    auto array = [&](const char* name, auto value_of) {
      s << ",\"" << name << "\":[";
      for (std::size_t i = 0; i < joints_.size(); ++i) {
        const SimMotor* m = sim_.motor(joints_[i].id);
        s << (i ? "," : "") << (m ? value_of(joints_[i], *m) : std::string("null"));
      }
      s << "]";
    };
    s << "{\"goal_writes\":" << c.goal_writes << ",\"instructions\":" << c.instructions << ",\"replies\":" << c.replies
      << ",\"dropped\":" << c.dropped << ",\"corrupted\":" << c.corrupted << ",\"truncated\":" << c.truncated
      << ",\"junked\":" << c.junked << ",\"bad_instructions\":" << bad_instructions_
      << ",\"plugged\":" << (plugged_ ? "true" : "false") << ",\"latency_ms\":" << number(latency_ms_)
      << ",\"wire_baud\":" << wire_baud_
      << ",\"t\":" << number(now_s()) << ",\"nonce\":" << options_.nonce;
    array("torque", [](const JointMotor&, const SimMotor& m) { return std::string(m.torqueOn() ? "true" : "false"); });
    array("present_rad", [](const JointMotor& j, const SimMotor& m) { return number(j.toJoint(m.presentPulses())); });
    array("goal_rad", [](const JointMotor& j, const SimMotor& m) { return number(j.toJoint(m.goalPulses())); });
    array("present_pulse", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.presentPulses()); });
    array("goal_pulse", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.goalPulses()); });
    array("min_limit_pulse", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.minLimit()); });
    array("max_limit_pulse", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.maxLimit()); });
    array("hardware_error", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.hardwareError()); });
    array("return_delay", [](const JointMotor&, const SimMotor& m) { return std::to_string(m.returnDelay()); });
    s << "}";
    return s.str();
  }

  Options options_;
  JointMotors joints_;
  SimBus sim_;
  Clock::time_point start_;
  Clock::time_point last_advance_;
  double latency_ms_ = 0;
  int wire_baud_ = 0;              // 0: no wire-time model
  Clock::time_point wire_free_{};  // wire-time model: when the bus line is next idle
  bool stop_ = false;
  bool plugged_ = true;
  int bus_fd_ = -1;
  int held_slave_fd_ = -1;
  int listen_fd_ = -1;
  int control_fd_ = -1;
  std::uint16_t bound_port_ = 0;
  std::string endpoint_;
  std::vector<ControlClient> control_clients_;
  PacketParser parser_;
  std::deque<PendingReply> pending_;
  std::vector<SimReply> replies_;
  std::uint64_t bad_instructions_ = 0;
  FILE* record_ = nullptr;
};

}  // namespace

int runMockBoard(const Options& options, const JointMotors& joints, const std::vector<SimMotorSetup>& motors) {
  if (::pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    std::fprintf(stderr, "ik6r-mockboard: pipe: %s\n", std::strerror(errno));
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  Server server(options, joints, motors);
  if (const PortStatus started = server.start(); !started.ok()) {
    std::fprintf(stderr, "ik6r-mockboard: %s\n", started.message.c_str());
    return 1;
  }
  server.run();
  return 0;
}

}  // namespace ik6r::mockboard
