// WebSocket target -> ik round trip against a running ik6r-server: one client sending a
// target every 1/rate seconds and timing each reply. Prints median, p99 and worst case.
// usage: ik6r-bench-ws-roundtrip HOST PORT [COUNT=5000] [RATE_HZ=1000]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s HOST PORT [COUNT] [RATE_HZ]\n", argv[0]);
    return 2;
  }
  const std::string host = argv[1], port = argv[2];
  const long count = argc > 3 ? std::atol(argv[3]) : 5000;
  const double rate = argc > 4 ? std::atof(argv[4]) : 1000.0;
  if (count <= 0 || !(rate > 0)) return 2;
  try {
    net::io_context ioc;
    net::ip::tcp::resolver resolver(ioc);
    websocket::stream<net::ip::tcp::socket> ws(ioc);
    net::connect(ws.next_layer(), resolver.resolve(host, port));
    ws.next_layer().set_option(net::ip::tcp::no_delay(true));
    ws.set_option(websocket::stream_base::decorator(
        [](websocket::request_type& req) { req.set(beast::http::field::sec_websocket_protocol, "ik6r.v1"); }));
    ws.handshake(host + ":" + port, "/ws");
    ws.text(true);
    beast::flat_buffer buffer;
    std::vector<double> rtt_us;
    rtt_us.reserve(static_cast<std::size_t>(count));
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
    auto next = Clock::now();
    long answered = 0;
    for (long seq = 1; seq <= count; ++seq) {
      // A small sweep of z, so every target is a new pose.
      const double z = 0.4 + 0.05 * std::sin(double(seq) * 0.01);
      nlohmann::json target = {{"op", "target"}, {"seq", seq},
                               {"pose", {{"position", {{"x", 0.6}, {"y", 0.1}, {"z", z}}},
                                         {"orientation", {{"x", 0}, {"y", 0.7071068}, {"z", 0}, {"w", 0.7071068}}}}}};
      const std::string text = target.dump();
      std::this_thread::sleep_until(next);
      next += period;
      const auto t0 = Clock::now();
      ws.write(net::buffer(text));
      for (;;) {  // skip hello, state and control frames until the ik reply for this seq
        buffer.clear();
        ws.read(buffer);
        const auto msg = nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false);
        if (msg.is_object() && msg.value("op", "") == "ik" && msg.value("seq", -1L) == seq) break;
      }
      rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      ++answered;
    }
    ws.close(websocket::close_code::normal);
    std::sort(rtt_us.begin(), rtt_us.end());
    auto pct = [&](double p) { return rtt_us[std::min(rtt_us.size() - 1, static_cast<std::size_t>(p / 100.0 * double(rtt_us.size())))]; };
    std::printf("ws_roundtrip targets=%ld rate_hz=%.0f rtt_us p50=%.1f p90=%.1f p99=%.1f p99.9=%.1f max=%.1f\n", answered, rate,
                pct(50), pct(90), pct(99), pct(99.9), rtt_us.back());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ws_roundtrip: %s\n", e.what());
    return 1;
  }
  return 0;
}
