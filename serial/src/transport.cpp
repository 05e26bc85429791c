#include "ik6r/dxl/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "termios_speed.hpp"

namespace ik6r::dxl {
namespace {

using Clock = Transport::Clock;

// Waits for `events` on fd until the deadline: 1 ready, 0 timeout, -1 hang-up or error.
int waitFor(int fd, short events, Clock::time_point deadline) noexcept {
  for (;;) {
    const auto now = Clock::now();
    const auto left = deadline > now ? deadline - now : Clock::duration::zero();
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
    struct timespec ts {};
    ts.tv_sec = static_cast<time_t>(ns / 1000000000);
    ts.tv_nsec = static_cast<long>(ns % 1000000000);
    struct pollfd p {};
    p.fd = fd;
    p.events = events;
    const int r = ppoll(&p, 1, &ts, nullptr);
    if (r < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    if (r == 0) return 0;
    if (p.revents & events) return 1;  // data first: a hang-up with data pending still delivers it
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return -1;
  }
}

class FdTransport final : public Transport {
 public:
  FdTransport(int fd, bool socket, double seconds_per_byte, std::string description)
      : fd_(fd), socket_(socket), seconds_per_byte_(seconds_per_byte), description_(std::move(description)) {}
  ~FdTransport() override {
    if (!socket_) {
      // Exclusive mode is a flag of the tty, not of this descriptor: left set, it would outlive
      // us where something else keeps the tty open (the mock board holds its pty slave).
      ::ioctl(fd_, TIOCNXCL);
      ::flock(fd_, LOCK_UN);
    }
    ::close(fd_);
  }
  FdTransport(const FdTransport&) = delete;
  FdTransport& operator=(const FdTransport&) = delete;

  IoResult writeAll(const std::uint8_t* data, std::size_t size, Clock::time_point deadline) override {
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = socket_ ? ::send(fd_, data + done, size - done, MSG_NOSIGNAL)
                                : ::write(fd_, data + done, size - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        const int w = waitFor(fd_, POLLOUT, deadline);
        if (w == 0) return IoResult::timeout;
        if (w < 0) return IoResult::link_down;
        continue;
      }
      return IoResult::link_down;  // 0 bytes written or a hard error (EIO, EPIPE, ...)
    }
    return IoResult::ok;
  }

  IoResult readSome(std::uint8_t* buffer, std::size_t capacity, std::size_t& got,
                    Clock::time_point deadline) override {
    got = 0;
    for (;;) {
      const int w = waitFor(fd_, POLLIN, deadline);
      if (w == 0) return IoResult::timeout;
      if (w < 0) return IoResult::link_down;
      const ssize_t n = ::read(fd_, buffer, capacity);
      if (n > 0) {
        got = static_cast<std::size_t>(n);
        return IoResult::ok;
      }
      if (n == 0) return IoResult::link_down;  // readable but nothing: EOF / hang-up
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      return IoResult::link_down;  // EIO, ENODEV, ENXIO, ECONNRESET, ...
    }
  }

  void discardInput() override {
    if (!socket_) {
      ::tcflush(fd_, TCIFLUSH);
      return;
    }
    std::uint8_t scratch[512];
    for (int k = 0; k < 64; ++k) {  // bounded: a peer flooding us cannot hold the cycle here
      const ssize_t n = ::recv(fd_, scratch, sizeof scratch, MSG_DONTWAIT);
      if (n <= 0) break;
    }
  }

  double secondsPerByte() const noexcept override { return seconds_per_byte_; }
  std::string describe() const override { return description_; }

 private:
  int fd_;
  bool socket_;
  double seconds_per_byte_;
  std::string description_;
};

speed_t standardSpeed(int baud) noexcept {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 2500000: return B2500000;
    case 3000000: return B3000000;
    case 3500000: return B3500000;
    case 4000000: return B4000000;
    default: return B0;
  }
}

std::string errnoText(const char* what, const std::string& path) {
  return std::string(what) + " " + path + ": " + std::strerror(errno);
}

// The pid holding an flock on the file behind `fd`, from /proc/locks; 0 if not found.
long flockHolder(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return 0;
  char key[64];
  std::snprintf(key, sizeof key, "%02x:%02x:%llu", major(st.st_dev), minor(st.st_dev),
                static_cast<unsigned long long>(st.st_ino));
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    // "1: FLOCK  ADVISORY  WRITE 1234 00:19:6 0 EOF"
    std::istringstream in(line);
    std::string number, kind, mode, access, device;
    long pid = 0;
    if (in >> number >> kind >> mode >> access >> pid >> device && kind == "FLOCK" && device == key) return pid;
  }
  return 0;
}

std::string inUse(const std::string& path, long pid) {
  return path + " is in use by another process" + (pid > 0 ? " (pid " + std::to_string(pid) + ")" : std::string()) +
         ": one bus, one driver";
}

// open_failed, closing `fd` only after the message was written (it reads errno and the fd's lock).
PortStatus openFailed(int fd, std::string message) {
  ::close(fd);
  return PortStatus::fail(PortCode::open_failed, std::move(message));
}

// Opened so that one bus has one driver: flock(LOCK_EX|LOCK_NB) before anything touches the
// line (another ik6r driver, or any tool that locks the same way, is refused), then TIOCEXCL so
// that later opens by unprivileged processes fail with EBUSY. Both end with the transport.
PortStatus openTty(const std::string& path, int baud, std::unique_ptr<Transport>& out) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return PortStatus::fail(PortCode::open_failed, errno == EBUSY ? inUse(path, 0) : errnoText("cannot open", path));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    return openFailed(fd, errno == EWOULDBLOCK ? inUse(path, flockHolder(fd)) : errnoText("cannot lock", path));
  struct termios tio {};
  if (!::isatty(fd) || ::tcgetattr(fd, &tio) != 0)
    return openFailed(fd, path + " is not a tty (use tcp://host:port for a network bridge)");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD | CS8;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_iflag = IGNPAR;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = standardSpeed(baud);
  if (speed != B0) {
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
  }
  if (::tcsetattr(fd, TCSANOW, &tio) != 0)
    return openFailed(fd, errnoText("cannot configure", path));
  if (speed == B0 && !detail::setCustomBaud(fd, baud))
    return openFailed(fd, errnoText(("cannot set " + std::to_string(baud) + " baud on").c_str(), path));
  if (::ioctl(fd, TIOCEXCL) != 0)
    return openFailed(fd, errnoText("cannot take exclusive use of", path));
  ::tcflush(fd, TCIOFLUSH);
  out = std::make_unique<FdTransport>(fd, false, 10.0 / baud, path + " @ " + std::to_string(baud));
  return {};
}

PortStatus openTcp(const std::string& url, int baud, std::unique_ptr<Transport>& out,
                   std::chrono::milliseconds connect_timeout) {
  std::string host, port;
  if (PortStatus parsed = parseTcpUrl(url, host, port); !parsed.ok()) return parsed;
  struct addrinfo hints {};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  struct addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0) return PortStatus::fail(PortCode::open_failed, "cannot resolve " + url + ": " + gai_strerror(rc));
  const auto deadline = Clock::now() + connect_timeout;
  std::string error = "cannot connect to " + url;
  for (struct addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    int ok = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (ok != 0 && errno == EINPROGRESS) {
      if (waitFor(fd, POLLOUT, deadline) == 1) {
        int so_error = 0;
        socklen_t len = sizeof so_error;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len);
        ok = so_error == 0 ? 0 : -1;
        errno = so_error;
      } else {
        errno = ETIMEDOUT;
      }
    }
    if (ok == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      ::freeaddrinfo(found);
      out = std::make_unique<FdTransport>(fd, true, 10.0 / baud, url);
      return {};
    }
    error = "cannot connect to " + url + ": " + std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return PortStatus::fail(PortCode::open_failed, error);
}

}  // namespace

const char* to_string(IoResult r) noexcept {
  switch (r) {
    case IoResult::ok: return "ok";
    case IoResult::timeout: return "timeout";
    case IoResult::link_down: return "link down";
  }
  return "unknown";
}

bool isSupportedBaud(int baud) noexcept {
  if (baud == 4500000 || baud == 10500000) return true;
  return baud >= 9600 && standardSpeed(baud) != B0;
}

PortStatus parseTcpUrl(const std::string& url, std::string& host, std::string& port) {
  const PortStatus bad = PortStatus::fail(PortCode::bad_url, "bad tcp url '" + url + "' (expected tcp://host:port)");
  const std::string scheme = "tcp://";
  if (url.compare(0, scheme.size(), scheme) != 0) return bad;
  const std::string rest = url.substr(scheme.size());
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size()) return bad;
  std::string name = rest.substr(0, colon);
  const std::string number = rest.substr(colon + 1);
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') name = name.substr(1, name.size() - 2);
  for (char c : number)
    if (c < '0' || c > '9') return bad;
  if (number.size() > 5 || std::stoi(number) > 65535) return bad;
  host = name;
  port = number;
  return {};
}

PortStatus openTransport(const std::string& port, int baud, std::unique_ptr<Transport>& out,
                         std::chrono::milliseconds connect_timeout) {
  out.reset();
  if (baud == 1200)
    return PortStatus::fail(PortCode::bad_config,
                            "1200 baud refused: an OpenCR reboots into its bootloader when the host sets 1200");
  if (!isSupportedBaud(baud)) return PortStatus::fail(PortCode::bad_config, "unsupported baud rate " + std::to_string(baud));
  if (port.rfind("tcp://", 0) == 0) return openTcp(port, baud, out, connect_timeout);
  if (port.empty()) return PortStatus::fail(PortCode::bad_config, "no serial port given");
  return openTty(port, baud, out);
}

}  // namespace ik6r::dxl
