#include "ik6r/dxl/transport.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <thread>
#include <vector>

#include "mockboard_process.hpp"

namespace ik6r::dxl {
namespace {

using Clock = Transport::Clock;

// A pty pair made here: the test plays the board on the master.
struct PtyPair {
  int master = -1;
  std::string slave;
  PtyPair() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    ::grantpt(master);
    ::unlockpt(master);
    slave = ::ptsname(master);
  }
  ~PtyPair() {
    if (master >= 0) ::close(master);
  }
};

TEST(Transport, RefusesTwelveHundredBaudBeforeOpening) {
  std::unique_ptr<Transport> none;
  const PortStatus opened = openTransport("/dev/this-does-not-exist", 1200, none);
  EXPECT_EQ(opened.code, PortCode::bad_config) << opened;
  EXPECT_EQ(none, nullptr);
  EXPECT_NE(opened.message.find("1200"), std::string::npos) << opened;
  EXPECT_NE(opened.message.find("bootloader"), std::string::npos) << opened;
}

TEST(Transport, SupportedRates) {
  for (int baud : {9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000})
    EXPECT_TRUE(isSupportedBaud(baud)) << baud;
  for (int baud : {0, -1, 1200, 300, 12345}) EXPECT_FALSE(isSupportedBaud(baud)) << baud;
}

TEST(Transport, ClearErrorsForMissingPortsAndNonTtys) {
  std::unique_ptr<Transport> none;
  PortStatus opened = openTransport("/dev/ik6r-no-such-port", 1000000, none);
  EXPECT_EQ(opened.code, PortCode::open_failed) << opened;
  EXPECT_NE(opened.message.find("/dev/ik6r-no-such-port"), std::string::npos);
  opened = openTransport("/dev/null", 1000000, none);
  EXPECT_EQ(opened.code, PortCode::open_failed) << opened;
  EXPECT_NE(opened.message.find("not a tty"), std::string::npos) << opened;
  EXPECT_EQ(openTransport("", 1000000, none).code, PortCode::bad_config);
  opened = openTransport("tcp://nohost", 1000000, none);
  EXPECT_EQ(opened.code, PortCode::bad_url) << opened;
  EXPECT_NE(opened.message.find("tcp://host:port"), std::string::npos) << opened;
  EXPECT_EQ(none, nullptr);
}

TEST(Transport, ParsesTcpUrls) {
  std::string host, port;
  EXPECT_TRUE(parseTcpUrl("tcp://127.0.0.1:5555", host, port).ok());
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, "5555");
  EXPECT_TRUE(parseTcpUrl("tcp://[::1]:80", host, port).ok());
  EXPECT_EQ(host, "::1");
  for (const char* bad : {"tcp://host:", "tcp://host:99999", "udp://host:1", "tcp://host:12a"}) {
    const PortStatus parsed = parseTcpUrl(bad, host, port);
    EXPECT_EQ(parsed.code, PortCode::bad_url) << bad;
    EXPECT_EQ(parsed.message, std::string("bad tcp url '") + bad + "' (expected tcp://host:port)");
  }
  EXPECT_EQ(host, "::1");  // untouched by a failed parse
  EXPECT_EQ(port, "80");
}

TEST(Transport, PtyRoundTripTimeoutAndHangUp) {
  PtyPair pty;
  PortStatus opened;
  std::unique_ptr<Transport> t;
  opened = openTransport(pty.slave, 1000000, t);
  ASSERT_TRUE(opened.ok() && t) << opened;
  EXPECT_DOUBLE_EQ(t->secondsPerByte(), 1e-5);
  const std::uint8_t out[] = {1, 2, 3};
  ASSERT_EQ(t->writeAll(out, 3, Clock::now() + std::chrono::seconds(5)), IoResult::ok);
  std::uint8_t in[8] = {};
  ASSERT_EQ(::read(pty.master, in, sizeof in), 3);  // raw mode: no echo, no translation
  EXPECT_EQ(in[2], 3);
  std::size_t got = 0;
  EXPECT_EQ(t->readSome(in, sizeof in, got, Clock::now() + std::chrono::milliseconds(20)), IoResult::timeout);
  const std::uint8_t reply[] = {0xFF, 0x0A, 0x0D};
  ASSERT_EQ(::write(pty.master, reply, 3), 3);
  ASSERT_EQ(t->readSome(in, sizeof in, got, Clock::now() + std::chrono::seconds(5)), IoResult::ok);
  EXPECT_EQ(got, 3u);
  EXPECT_EQ(in[1], 0x0A);
  // The board side goes away: EOF/hang-up is link loss, on read and on write.
  ::close(pty.master);
  pty.master = -1;
  EXPECT_EQ(t->readSome(in, sizeof in, got, Clock::now() + std::chrono::seconds(5)), IoResult::link_down);
  EXPECT_EQ(t->writeAll(out, 3, Clock::now() + std::chrono::seconds(5)), IoResult::link_down);
}

// Fault matrix S9: a signal arriving while the driver waits (poll) or reads makes the call
// fail with EINTR; that is a retry, never a timeout, a link loss or a length underflow. A
// SIGALRM without SA_RESTART every 200 us keeps interrupting while the board answers late.
volatile std::sig_atomic_t g_signals = 0;
extern "C" void ik6rCountSignal(int) { g_signals = g_signals + 1; }

TEST(Transport, SignalsDuringAReadOrWriteAreRetried) {
  PtyPair pty;
  PortStatus opened;
  std::unique_ptr<Transport> t;
  opened = openTransport(pty.slave, 1000000, t);
  ASSERT_TRUE(opened.ok() && t) << opened;
  struct sigaction act {}, old_act{};
  act.sa_handler = ik6rCountSignal;
  sigemptyset(&act.sa_mask);
  act.sa_flags = 0;  // no SA_RESTART: poll and read return EINTR
  ASSERT_EQ(::sigaction(SIGALRM, &act, &old_act), 0);
  itimerval storm{{0, 200}, {0, 200}}, off{};
  ASSERT_EQ(::setitimer(ITIMER_REAL, &storm, nullptr), 0);
  int master = pty.master;
  std::thread board([master] {
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    const std::uint8_t reply[] = {0xFF, 0xFF, 0xFD, 0x00, 0x01};
    (void)::write(master, reply, sizeof reply);
  });
  std::uint8_t in[16] = {};
  std::size_t got = 0;
  const IoResult read = t->readSome(in, sizeof in, got, Clock::now() + std::chrono::seconds(5));
  board.join();
  std::vector<std::uint8_t> big(512, 0x55);  // fits the pty buffer: nothing need read it
  const IoResult write = t->writeAll(big.data(), big.size(), Clock::now() + std::chrono::seconds(5));
  ::setitimer(ITIMER_REAL, &off, nullptr);
  ::sigaction(SIGALRM, &old_act, nullptr);
  EXPECT_GT(g_signals, 50) << "the storm did not interrupt the wait";
  EXPECT_EQ(read, IoResult::ok);
  EXPECT_GE(got, 1u);
  EXPECT_LE(got, 5u);
  EXPECT_EQ(in[0], 0xFF);
  EXPECT_EQ(write, IoResult::ok);
}

// Two drivers on one bus is how one server's probes reached another server's motors: the
// second open of a port, by any path that leads to it, is refused and names the device.
TEST(Transport, SecondOpenOfAPortIsRefusedAsInUse) {
  PtyPair pty;
  const test::ScopedTempDir dir;
  const std::string link = dir.path + "/bus";
  ASSERT_EQ(::symlink(pty.slave.c_str(), link.c_str()), 0);
  PortStatus opened;
  std::unique_ptr<Transport> first;
  opened = openTransport(pty.slave, 1000000, first);
  ASSERT_TRUE(opened.ok() && first) << opened;
  for (const std::string& path : {pty.slave, link}) {
    std::unique_ptr<Transport> none;
    opened = openTransport(path, 1000000, none);
    EXPECT_EQ(opened.code, PortCode::open_failed) << path;
    EXPECT_EQ(none, nullptr) << path;
    EXPECT_NE(opened.message.find(path + " is in use by another process"), std::string::npos) << opened;
    EXPECT_NE(opened.message.find("(pid " + std::to_string(::getpid()) + ")"), std::string::npos) << opened;  // the holder
  }
  // Released on close: the next driver gets it.
  first.reset();
  std::unique_ptr<Transport> second;
  opened = openTransport(link, 1000000, second);
  EXPECT_TRUE(opened.ok() && second) << opened;
  ::unlink(link.c_str());
}

// The lock is the ordinary flock(2) any other program sees, and the tty is in exclusive mode
// (TIOCEXCL) while held; both are dropped on close.
TEST(Transport, HoldsAnFlockAndExclusiveModeUntilClosed) {
  PtyPair pty;
  PortStatus opened;
  std::unique_ptr<Transport> t;
  opened = openTransport(pty.slave, 1000000, t);
  ASSERT_TRUE(opened.ok() && t) << opened;
  const int probe = ::open(pty.slave.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);  // root passes TIOCEXCL
  ASSERT_GE(probe, 0);
  int exclusive = -1;
  ASSERT_EQ(::ioctl(probe, TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 1);
  EXPECT_NE(::flock(probe, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(errno, EWOULDBLOCK);
  // Another process is refused as well.
  const pid_t child = ::fork();
  if (child == 0) {
    std::unique_ptr<Transport> none;
    const PortStatus refused = openTransport(pty.slave, 1000000, none);
    ::_exit(!refused.ok() && none == nullptr && refused.message.find("in use") != std::string::npos ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  t.reset();
  ASSERT_EQ(::ioctl(probe, TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 0);
  EXPECT_EQ(::flock(probe, LOCK_EX | LOCK_NB), 0);
  ::close(probe);
}

TEST(Transport, NonStandardRateOnAPty) {
  PtyPair pty;
  PortStatus opened;
  std::unique_ptr<Transport> t;
  opened = openTransport(pty.slave, 4500000, t);
  ASSERT_TRUE(opened.ok() && t) << opened;
  EXPECT_NEAR(t->secondsPerByte(), 10.0 / 4500000, 1e-15);
}

TEST(Transport, TcpConnectEchoAndPeerClose) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t len = sizeof addr;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::string url = "tcp://127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
  PortStatus opened;
  std::unique_ptr<Transport> t;
  opened = openTransport(url, 1000000, t);
  ASSERT_TRUE(opened.ok() && t) << opened;
  const int peer = ::accept(listener, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  const std::uint8_t out[] = {9, 8, 7};
  ASSERT_EQ(t->writeAll(out, 3, Clock::now() + std::chrono::seconds(5)), IoResult::ok);
  std::uint8_t in[8];
  ASSERT_EQ(::recv(peer, in, 3, MSG_WAITALL), 3);
  ASSERT_EQ(::send(peer, in, 3, 0), 3);
  std::size_t got = 0;
  ASSERT_EQ(t->readSome(in, sizeof in, got, Clock::now() + std::chrono::seconds(5)), IoResult::ok);
  EXPECT_EQ(in[0], 9);
  ::close(peer);
  EXPECT_EQ(t->readSome(in, sizeof in, got, Clock::now() + std::chrono::seconds(5)), IoResult::link_down);
  ::close(listener);
  // Nobody listening any more: a clear refusal.
  std::unique_ptr<Transport> none;
  opened = openTransport(url, 1000000, none);
  EXPECT_EQ(opened.code, PortCode::open_failed) << opened;
  EXPECT_NE(opened.message.find(url), std::string::npos) << opened;
}

}  // namespace
}  // namespace ik6r::dxl
