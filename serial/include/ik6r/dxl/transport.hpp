#pragma once
// Byte pipes to the bus: a tty (USB serial, OpenCR CDC-ACM, or a pty slave) or a TCP socket
// (ser2net, docker compose). One small interface; the Bus above it frames packets.
// Link loss is reported, never hidden: EOF, POLLHUP/POLLERR, EIO, ENODEV, ENXIO, EPIPE and
// ECONNRESET are all `link_down` (a pty whose master closed reads EOF forever).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "ik6r/dxl/status.hpp"

namespace ik6r::dxl {

enum class IoResult : std::uint8_t { ok, timeout, link_down };
const char* to_string(IoResult r) noexcept;

class Transport {
 public:
  using Clock = std::chrono::steady_clock;
  virtual ~Transport() = default;

  // Writes every byte before the deadline (timeout otherwise).
  virtual IoResult writeAll(const std::uint8_t* data, std::size_t size, Clock::time_point deadline) = 0;
  // Waits for at least one byte until the deadline; `got` is set on ok.
  virtual IoResult readSome(std::uint8_t* buffer, std::size_t capacity, std::size_t& got,
                            Clock::time_point deadline) = 0;
  // Throws away bytes already received (late replies of an earlier transaction).
  virtual void discardInput() = 0;
  // Wire time of one byte (10 bits at the bus baud), for timeouts.
  virtual double secondsPerByte() const noexcept = 0;
  virtual std::string describe() const = 0;
};

// True for the rates a tty may be opened at: the standard termios rates from 9600 up, and
// 1M..4.5M (and 10.5M) for the Dynamixel baud table. Never 1200 (an OpenCR reboots into its
// bootloader when the host sets 1200).
bool isSupportedBaud(int baud) noexcept;

// "tcp://host:port" opens a TCP connection (baud only sets the timeout estimate); anything
// else is a tty path opened raw 8N1 at `baud`, O_NOCTTY, exclusively: flock(LOCK_EX|LOCK_NB)
// and TIOCEXCL, both released when the transport is destroyed. The transport goes to `out`
// (reset on failure). Fails with bad_config (the baud, an empty port), bad_url or open_failed;
// a port held by another driver gives "PATH is in use by another process (pid N)...".
PortStatus openTransport(const std::string& port, int baud, std::unique_ptr<Transport>& out,
                         std::chrono::milliseconds connect_timeout = std::chrono::milliseconds(2000));

// Splits "tcp://host:port" (host and port untouched on failure); bad_url if `url` is not of
// that form.
PortStatus parseTcpUrl(const std::string& url, std::string& host, std::string& port);

}  // namespace ik6r::dxl
