// The server: the acceptor, the state broadcast, the I/O threads and the shutdown. The sessions
// are in http_session.cpp and ws_session.cpp, what they share in shared.hpp.
#include "ik6r/server/server.hpp"

#include <algorithm>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>

#include "shared.hpp"

namespace ik6r::server {

bool isLoopback(const std::string& address) noexcept {
  boost::system::error_code ec;
  const auto a = net::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

// ---------------------------------------------------------------------------------------------
struct Server::Impl {
  Shared shared;
  tcp::acceptor acceptor;
  net::steady_timer state_timer;
  net::steady_timer stop_timer;
  std::uint64_t state_seq = 0;
  std::once_flag shutdown_once;

  Impl(ServerConfig c, const ArmDescription& arm, Supervisor& supervisor)
      : shared(std::move(c), arm, supervisor), acceptor(shared.ioc), state_timer(shared.ioc), stop_timer(shared.ioc) {}

  void accept() {
    acceptor.async_accept(net::make_strand(shared.ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
      } else {
        beast::error_code ignored;
        const auto peer = socket.remote_endpoint(ignored);
        std::optional<ConnectionSlot> slot =
            ignored || shared.stopping ? std::nullopt : shared.admit(peer.address().to_string());
        if (!slot) {
          socket.close(ignored);  // refuse fast: the lease holder's stream keeps its cadence
        } else {
          // Small frames must not wait for an ACK (Nagle + delayed ACK cost 40 ms per reply).
          socket.set_option(tcp::no_delay(true), ignored);
          startHttpSession(std::move(socket), shared, std::move(*slot));
        }
      }
      if (acceptor.is_open()) accept();
    });
  }

  void scheduleState() {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / shared.config.state_rate_hz));
    state_timer.expires_after(period);
    state_timer.async_wait([this](beast::error_code ec) {
      if (ec || shared.stopping) return;
      publishState();
      scheduleState();
    });
  }

  void publishState() {
    for (const auto& e : shared.supervisor.takeEvents()) {
      // The bus's state changes go to the log as well: an operator reading it later sees when
      // the arm ran slower than asked.
      if (shared.config.log && (e.code == "BUS_SATURATED" || e.code == "BUS_RECOVERED")) shared.config.log(e.code + ": " + e.message);
      Json w = warningJson(e.code, e.message, e.value, e.joint);
      w["op"] = "warning";
      const auto msg = std::make_shared<const std::string>(toWire(w));
      for (auto& s : shared.liveSessions()) s->post(msg);
    }
    const auto sessions = shared.liveSessions();
    if (sessions.empty()) return;
    const SupervisorSnapshot snap = shared.supervisor.snapshot();
    Json state = stateJson(shared.arm, snap, shared.stateContext(++state_seq), "");
    state["op"] = "state";
    const auto observer_frame = std::make_shared<const std::string>(toWire(state));
    std::shared_ptr<const std::string> controller_frame;
    if (snap.controller) {
      state["you_control"] = true;
      controller_frame = std::make_shared<const std::string>(toWire(state));
    }
    for (auto& s : sessions)
      s->postState(snap.controller && s->id() == *snap.controller ? controller_frame : observer_frame);
  }
};

Server::Server(ServerConfig config, const ArmDescription& arm, Supervisor& supervisor)
    : impl_(std::make_unique<Impl>(std::move(config), arm, supervisor)) {
  Shared& s = impl_->shared;
  s.access.token = s.config.token;
  s.hello_robot = {{"name", arm.name}, {"joint_names", arm.joint_names}, {"limits", limitsJson(arm)}};
  Json info = {{"name", "ik6r-server"},
               {"version", PROJECT_VERSION_STRING},
               {"robot", arm.name},
               {"joint_names", arm.joint_names},
               {"limits", limitsJson(arm)},
               {"units", {{"length", "m"}, {"angle", "rad"}, {"time", "s"}}},
               {"capabilities", {"ik", "fk", "move", "estop", "control", "ws", "variants"}},
               {"serial", {{"port", s.config.serial_port}, {"kind", s.config.serial_kind}}},
               {"stale_timeout_s", supervisor.config().stale_timeout_s},
               {"tcp_speed_max", supervisor.config().tcp_speed_max},
               {"token_required", !s.config.token.empty()}};
  // The reachability map: computed on the first GET, off the control path (reachability_cache.hpp).
  s.reachability = std::make_unique<ReachabilityCache>(arm.arm);
  s.rest = std::make_unique<RestApi>(arm, supervisor, std::move(info), [&s] { return s.stateContext(0); }, s.config.meshes,
                                     [&s] {
                                       ReachabilityCache::Answer a = s.reachability->get();
                                       return RestApi::TextAnswer{a.status, std::move(a.body)};
                                     });
  s.ws = std::make_unique<WsApi>(arm, supervisor, [&s](const std::string& client) { return s.controlMessage(client); },
                                 [&s] { return s.stamp(); });
}

Server::~Server() = default;

void Server::listen() {
  Shared& s = impl_->shared;
  beast::error_code ec;
  const auto address = net::ip::make_address(s.config.bind, ec);
  if (ec) throw std::runtime_error("--bind " + s.config.bind + ": " + ec.message());
  const tcp::endpoint endpoint{address, s.config.port};
  auto& acc = impl_->acceptor;
  acc.open(endpoint.protocol(), ec);
  if (!ec) acc.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acc.bind(endpoint, ec);
  if (!ec) acc.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + s.config.bind + ":" + std::to_string(s.config.port) + ": " + ec.message());
  s.bound_port = acc.local_endpoint().port();
  const std::string port = std::to_string(s.bound_port);
  for (const char* host : {"127.0.0.1", "localhost", "[::1]"}) {
    s.access.origins.push_back(std::string("http://") + host + ":" + port);
    s.access.hosts.push_back(std::string(host) + ":" + port);
  }
  if (!isLoopback(s.config.bind)) {
    s.access.hosts.clear();  // reachable under names we cannot know; the token protects it instead
    if (s.config.bind != "0.0.0.0" && s.config.bind != "::") s.access.origins.push_back("http://" + s.config.bind + ":" + port);
  }
  for (const auto& o : s.config.allowed_origins) s.access.origins.push_back(lower(o));
}

unsigned short Server::port() const noexcept { return impl_->shared.bound_port; }

void Server::run(bool handle_signals) {
  Shared& s = impl_->shared;
  std::optional<net::signal_set> signals;
  if (handle_signals) {
    signals.emplace(s.ioc, SIGINT, SIGTERM);
    signals->async_wait([this](beast::error_code ec, int) {
      if (!ec) shutdown();
    });
  }
  impl_->accept();
  impl_->scheduleState();
  // The last net (Beast's advanced server does the same): an exception that escapes a
  // completion handler unwinds out of run(); log it and go back into the loop, so that no
  // single connection can end the process and with it every other client and the e-stop path.
  auto serve = [&s] {
    for (;;) {
      try {
        s.ioc.run();
        return;
      } catch (const std::exception& e) {
        s.internalError("the I/O loop", e.what());
      } catch (...) {
        s.internalError("the I/O loop", "an exception that is not std::exception");
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 1; i < std::max(1, s.config.io_threads); ++i) threads.emplace_back(serve);
  serve();
  for (auto& t : threads) t.join();
}

void Server::shutdown() {
  std::call_once(impl_->shutdown_once, [this] {
    Shared& s = impl_->shared;
    // Order matters: first the arm holds, then the clients hear why, then the loop stops.
    s.supervisor.shutdownHold();
    s.stopping = true;
    net::post(s.ioc, [this] {
      Shared& sh = impl_->shared;
      beast::error_code ec;
      impl_->acceptor.close(ec);
      impl_->state_timer.cancel();
      for (auto& session : sh.liveSessions()) session->postClose();
      // Give the close handshakes a moment; stop once every WebSocket is gone or time is up.
      auto poll = std::make_shared<std::function<void(int)>>();
      *poll = [this, poll](int left) {
        Shared& sh2 = impl_->shared;
        if (sh2.wsClients() == 0 || left == 0) {
          sh2.ioc.stop();
          return;
        }
        impl_->stop_timer.expires_after(std::chrono::milliseconds(20));
        impl_->stop_timer.async_wait([poll, left](beast::error_code) { (*poll)(left - 1); });
      };
      (*poll)(75);  // at most 1.5 s
    });
  });
}

}  // namespace ik6r::server
