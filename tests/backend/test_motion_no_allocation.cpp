// The motion path allocates nothing. One bus cycle of the Dynamixel driver
// runs the supervisor's step (the driver's motion clock), sends the goal frame, reads the
// feedback and, when due, the status; a counting global operator new proves that none of it
// touches the heap once the buffers have their size. The motors are the mock board's SimBus
// behind an in-process transport; what that far side of the wire allocates is not counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/dxl/arm_driver.hpp"
#include "ik6r/dxl/joint_mapping.hpp"
#include "ik6r/dxl/packet_parser.hpp"
#include "ik6r/dxl/sim_bus.hpp"
#include "ik6r/dxl/transport.hpp"
#include "ik6r/motion/supervisor.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void* counted(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

// The far side of the wire: not the driver's allocations.
class Uncounted {
 public:
  Uncounted() : was_(g_counting.exchange(false)) {}
  ~Uncounted() { g_counting.store(was_); }
  Uncounted(const Uncounted&) = delete;
  Uncounted& operator=(const Uncounted&) = delete;

 private:
  bool was_;
};
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ik6r {
namespace {

using namespace ik6r::dxl;
using Clock = std::chrono::steady_clock;

// Instruction bytes in; the simulated motors' status bytes out at once (nothing to wait for).
class SimTransport final : public Transport {
 public:
  explicit SimTransport(SimBus& bus) : bus_(bus) {}

  IoResult writeAll(const std::uint8_t* data, std::size_t size, Clock::time_point) override {
    Uncounted far_side;
    parser_.feed(data, size);
    for (;;) {
      const ParseResult r = parser_.next(packet_);
      if (r == ParseResult::need_more) break;
      if (r != ParseResult::packet) continue;
      replies_.clear();
      bus_.handle(packet_, replies_);
      for (const SimReply& reply : replies_) rx_.insert(rx_.end(), reply.bytes.begin(), reply.bytes.end());
    }
    bus_.advance(0.01);
    return IoResult::ok;
  }
  IoResult readSome(std::uint8_t* buffer, std::size_t capacity, std::size_t& got, Clock::time_point) override {
    Uncounted far_side;
    if (rx_.empty()) return IoResult::timeout;
    got = std::min(capacity, rx_.size());
    std::memcpy(buffer, rx_.data(), got);
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(got));
    return IoResult::ok;
  }
  void discardInput() override {
    Uncounted far_side;
    rx_.clear();
  }
  double secondsPerByte() const noexcept override { return 1e-5; }  // 1 Mbps
  std::string describe() const override { return "an in-process SimBus"; }

 private:
  SimBus& bus_;
  PacketParser parser_;
  Packet packet_;
  std::vector<SimReply> replies_;
  std::vector<std::uint8_t> rx_;
};

constexpr std::array<double, 6> kStart{0.0, 1.2, 1.5, 0.0, 0.4, 0.0};

TEST(MotionPath, ASupervisorStepAndABusCycleAllocateNothing) {
  const ArmDescription arm = paperArmDescription();
  JointMotors joints{};
  const PortStatus mapped = mapJoints(arm, joints);
  ASSERT_TRUE(mapped.ok()) << mapped;
  std::vector<SimMotorSetup> motors;
  for (std::size_t i = 0; i < 6; ++i) motors.push_back({joints[i].id, joints[i].model, joints[i].toPulses(kStart[i]), 0, 7});
  SimBus bus(motors, 1);

  DriverConfig config;
  config.port = "sim";
  config.arm = arm;
  config.cycle_thread = false;  // the test runs each cycle
  config.open_transport = [&bus](std::unique_ptr<Transport>& out) {
    out.reset(new SimTransport(bus));
    return PortStatus{};
  };
  const std::unique_ptr<ArmDriver> driver = makeArmDriver(config);
  const PortStatus started = driver->start();
  ASSERT_TRUE(started.ok()) << started;

  server::Supervisor supervisor(arm, driver.get());
  ASSERT_TRUE(supervisor.clockedByDriver());
  ASSERT_TRUE(supervisor.requestControl("t"));
  ASSERT_TRUE(supervisor.arm("t").ok());
  Joints<double> target = kStart;
  target[0] += 0.45;
  target[5] -= 0.45;
  ASSERT_TRUE(supervisor.moveTarget("t", target, Clock::now()).ok());

  // Each cycle about one period after the last, as the driver's own thread runs them.
  const auto cycle = [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    driver->cycleOnce();
    supervisor.tick(Clock::now());  // the control loop's watchdogs
  };
  for (int i = 0; i < 20; ++i) cycle();  // buffers reach their size; the arm is under way
  const ArmState before = driver->state();
  ASSERT_EQ(before.link, LinkState::connected) << before.message;
  ASSERT_TRUE(before.torque_on) << before.message;

  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 10; ++i) cycle();  // with status polls (every 5th cycle) among them
  const ArmState after = driver->state();
  g_counting = false;

  EXPECT_EQ(g_allocations.load(), 0) << "allocations in 10 cycles of the motion path";
  EXPECT_EQ(after.link, LinkState::connected) << after.message;
  EXPECT_GE(after.cycles, before.cycles + 10);
  EXPECT_GT(after.goal_frames, before.goal_frames);  // goals went out: the step ran each cycle
  EXPECT_NE(after.goal[0], before.goal[0]);
  EXPECT_FALSE(after.fault);
}

}  // namespace
}  // namespace ik6r
