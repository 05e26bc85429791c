// Serial bridge benchmarks against the real mock board process over a pty.
//   bench_serial --benchmark_filter=FullCycle     cycles/s (items_per_second)
//   bench_serial --benchmark_filter=RoundTrip     p50/p90/p99/max of one read round trip (us)
//   bench_serial --benchmark_filter=WireCycle     one bus cycle with the mock's wire-time model
//                                                 at 57,600 / 1 M / 4.5 M baud (ms per cycle)
//   bench_serial --benchmark_filter=DriverAtBaud  the driver asked for 100 Hz at those bauds (3 s):
//                                                 measured rate and saturation (fault matrix S10)
// The mock runs as a separate process, so the figures include two context switches per
// transaction and the pty line discipline: what the driver sees with the mock, not a U2D2.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ik6r/dxl/arm_driver.hpp"
#include "ik6r/dxl/bus.hpp"
#include "ik6r/dxl/control_table.hpp"
#include "mockboard_process.hpp"

namespace {

using namespace ik6r::dxl;

struct Rig {
  test::MockBoardProcess mock;
  std::unique_ptr<Transport> transport;
  std::unique_ptr<Bus> bus;
  std::vector<std::uint8_t> ids{1, 2, 3, 4, 5, 6};

  // wire_baud 0: no wire-time model (bytes as fast as the pty passes them).
  explicit Rig(int wire_baud = 0)
      : mock(wire_baud > 0 ? std::vector<std::string>{"--wire-baud", std::to_string(wire_baud)} : std::vector<std::string>{}) {
    const PortStatus opened = openTransport(mock.endpoint(), wire_baud > 0 ? wire_baud : 1000000, transport);
    if (!opened.ok()) throw std::runtime_error(opened.message);  // a benchmark's set-up, not the driver
    bus = std::make_unique<Bus>(*transport, std::chrono::milliseconds(50));
    for (std::uint8_t id : ids) bus->write(id, pro::kReturnDelayTime, {0});  // as the driver does
    bus->write(kBroadcastId, pro::kTorqueEnable, {1});
  }
};

void BM_FullCycle(benchmark::State& state) {
  Rig rig;
  std::vector<Reply> replies;
  std::int32_t wiggle = 0;
  std::uint64_t failed = 0;
  for (auto _ : state) {
    Bus::Entries goals;
    for (std::uint8_t id : rig.ids) goals.push_back({id, le32(wiggle)});
    wiggle = (wiggle + 7) % 1000;
    rig.bus->syncWrite(pro::kGoalPosition, 4, goals);
    rig.bus->syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, rig.ids, replies);
    for (const Reply& r : replies) failed += r.ok() ? 0 : 1;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["failed_replies"] = double(failed);
}
BENCHMARK(BM_FullCycle)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

void BM_RoundTrip(benchmark::State& state) {
  Rig rig;
  std::vector<double> us;
  us.reserve(100000);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const Reply r = rig.bus->read(1, pro::kPresentPosition, 4);
    const auto t1 = std::chrono::steady_clock::now();
    if (r.ok()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) { return us.empty() ? 0.0 : us[std::min(us.size() - 1, std::size_t(p * double(us.size())))]; };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p90_us"] = pct(0.90);
  state.counters["p99_us"] = pct(0.99);
  state.counters["max_us"] = us.empty() ? 0.0 : us.back();
  state.counters["lost"] = double(state.iterations()) - double(us.size());
}
BENCHMARK(BM_RoundTrip)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

// One driver cycle's bus traffic (6-goal sync write + feedback sync read of 611..622) through
// the mock's wire-time model. wire_ms is the arithmetic: (44 + 20 + 6 x 23) bytes x 10 / baud.
void BM_WireCycle(benchmark::State& state) {
  const int baud = int(state.range(0));
  Rig rig(baud);
  std::vector<Reply> replies;
  std::int32_t wiggle = 0;
  std::uint64_t failed = 0;
  for (auto _ : state) {
    Bus::Entries goals;
    for (std::uint8_t id : rig.ids) goals.push_back({id, le32(wiggle)});
    wiggle = (wiggle + 7) % 1000;
    rig.bus->syncWrite(pro::kGoalPosition, 4, goals);
    rig.bus->syncRead(pro::kFeedbackBlock, pro::kFeedbackBlockLength, rig.ids, replies);
    for (const Reply& r : replies) failed += r.ok() ? 0 : 1;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["wire_ms"] = (44 + 20 + 6 * 23) * 10.0 / baud * 1e3;
  state.counters["failed_replies"] = double(failed);
}
BENCHMARK(BM_WireCycle)->Arg(57600)->Arg(1000000)->Arg(4500000)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// The driver asked for 100 Hz with the mock's wire at 57,600 / 1 M / 4.5 M baud: the cycle rate
// it measures (cycle_rate_hz, its last 32 cycles), the mean bus time of a cycle, and whether it
// reports the bus saturated. Idle arm: no goal frames, the status poll every 5th cycle.
void BM_DriverAtBaud(benchmark::State& state) {
  const int baud = int(state.range(0));
  test::MockBoardProcess mock({"--wire-baud", std::to_string(baud)});
  DriverConfig config;
  config.port = mock.link();
  config.baud = baud;
  config.arm = ik6r::paperArmDescription();
  config.cycle_hz = 100;
  config.reply_margin_s = 0.05;
  auto driver = makeArmDriver(config);
  if (const PortStatus started = driver->start(); !started.ok()) {
    state.SkipWithError(started.message.c_str());
    return;
  }
  const std::uint64_t c0 = driver->state().cycles;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    benchmark::DoNotOptimize(driver->state());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ArmState s = driver->state();
  state.counters["cycles_per_s"] = double(s.cycles - c0) / seconds;
  state.counters["cycle_rate_hz"] = s.cycle_rate_hz;
  state.counters["cycle_busy_ms"] = s.cycle_busy_s * 1e3;
  state.counters["saturated"] = s.bus_saturated ? 1 : 0;
  state.counters["link_quality"] = s.link_quality;
  if (!s.bus_warning.empty()) state.SetLabel(s.bus_warning);
  driver->stop();
}
BENCHMARK(BM_DriverAtBaud)->Arg(57600)->Arg(1000000)->Arg(4500000)->Unit(benchmark::kMillisecond)->Iterations(300)->UseRealTime();

// The driver's own cycle thread asked for 1 kHz: how many cycles it really completes.
void BM_DriverCycleRate(benchmark::State& state) {
  test::MockBoardProcess mock;
  DriverConfig config;
  config.port = mock.link();
  config.arm = ik6r::paperArmDescription();
  config.cycle_hz = 1000;
  config.status_every_cycles = 10;
  config.reply_margin_s = 0.05;  // as the bus rig: a loaded machine should not turn into timeouts
  auto driver = makeArmDriver(config);
  if (const PortStatus started = driver->start(); !started.ok()) {
    state.SkipWithError(started.message.c_str());
    return;
  }
  const std::uint64_t c0 = driver->state().cycles;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    benchmark::DoNotOptimize(driver->state());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ArmState s = driver->state();
  state.counters["cycles_per_s"] = double(s.cycles - c0) / seconds;
  state.counters["link_quality"] = s.link_quality;
  driver->stop();
}
BENCHMARK(BM_DriverCycleRate)->Unit(benchmark::kMicrosecond)->MinTime(2.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
