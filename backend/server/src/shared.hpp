#pragma once
// What every connection of the server shares (private to backend/server/src): the config, the
// APIs, the I/O context, the connection limits, the registry of WebSocket sessions; and how a
// session is started. The sessions themselves only move bytes: RestApi and WsApi decide.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http.hpp>

#include "ik6r/server/reachability_cache.hpp"
#include "ik6r/server/access.hpp"
#include "ik6r/server/rest_api.hpp"
#include "ik6r/server/server.hpp"
#include "ik6r/server/ws_api.hpp"
#include "ik6r/wire/api.hpp"
#include "ik6r/wire/state_message.hpp"

namespace ik6r::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

inline constexpr std::size_t kMaxQueuedEvents = 256;  // per WebSocket: beyond this the client is too slow

// `bytes` random bytes as lower-case hex (session ids).
std::string randomHex(std::size_t bytes);

struct Shared;

// One accepted connection's share of the limits, released when it is destroyed; it moves from
// the HTTP session to the WebSocket session on an upgrade. Reserved: a slot beyond the limits.
class ConnectionSlot {
 public:
  ConnectionSlot(Shared& shared, std::string address, bool reserved) noexcept
      : shared_(&shared), address_(std::move(address)), reserved_(reserved) {}
  ConnectionSlot(ConnectionSlot&& o) noexcept
      : shared_(std::exchange(o.shared_, nullptr)), address_(std::move(o.address_)), reserved_(o.reserved_) {}
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(ConnectionSlot&&) = delete;
  ~ConnectionSlot();
  bool reserved() const noexcept { return reserved_; }

 private:
  Shared* shared_;
  std::string address_;
  bool reserved_;
};


// A WebSocket session as the rest of the server sees it (ws_session.cpp): frames posted from any
// thread, the latest-wins slots for state and control, and a close.
class WsPeer {
 public:
  virtual ~WsPeer() = default;
  virtual const std::string& id() const noexcept = 0;
  virtual void post(std::shared_ptr<const std::string> msg) = 0;
  virtual void postState(std::shared_ptr<const std::string> msg) = 0;
  virtual void postControl(std::shared_ptr<const std::string> msg) = 0;
  virtual void postClose() = 0;
};

// Everything a connection needs, shared by all of them.
struct Shared {
  ServerConfig config;
  const ArmDescription& arm;
  Supervisor& supervisor;
  std::unique_ptr<ReachabilityCache> reachability;  // before rest: its answers go through rest
  std::unique_ptr<RestApi> rest;
  std::unique_ptr<WsApi> ws;
  Json hello_robot;
  net::io_context ioc;
  // Connection accounting (ServerConfig's limits), under limits_mutex.
  std::mutex limits_mutex;
  std::size_t connections = 0;  // ordinary slots in use (HTTP and WebSocket)
  std::size_t reserved = 0;     // reserved slots in use
  std::unordered_map<std::string, std::size_t> per_address;
  std::atomic<std::uint64_t> refused_connections{0};
  std::atomic<std::uint64_t> dropped_state_frames{0};
  std::atomic<std::uint64_t> internal_errors{0};
  std::atomic<bool> stopping{false};
  unsigned short bound_port = 0;
  AccessPolicy access;  // token, and the Origin and Host allowlists (filled once the port is known)
  Clock::time_point started = Clock::now();

  std::mutex sessions_mutex;
  std::unordered_map<std::string, std::weak_ptr<WsPeer>> sessions;

  Shared(ServerConfig c, const ArmDescription& a, Supervisor& s) : config(std::move(c)), arm(a), supervisor(s) {}

  int wsClients() {
    std::lock_guard lock(sessions_mutex);
    return static_cast<int>(sessions.size());
  }
  std::vector<std::shared_ptr<WsPeer>> liveSessions() {
    std::vector<std::shared_ptr<WsPeer>> out;
    std::lock_guard lock(sessions_mutex);
    for (auto& [id, w] : sessions)
      if (auto s = w.lock()) out.push_back(std::move(s));
    return out;
  }
  double stamp() const { return std::chrono::duration<double>(Clock::now() - started).count(); }
  StateContext stateContext(std::uint64_t seq) {
    return {seq, stamp(), wsClients(), dropped_state_frames.load(), internal_errors.load()};
  }
  // A handler threw something that is not a client's fault: count it, report it, keep serving.
  void internalError(const std::string& where, const char* what) {
    ++internal_errors;
    if (config.log) config.log("internal error in " + where + ": " + printable(what) + " (still serving)");
  }
  Json controlMessage(const std::string& client) {
    const auto owner = supervisor.controller();
    const int clients = wsClients();
    const bool owner_ws = owner && owner->rfind("ws-", 0) == 0;
    const std::string owner_name = owner ? supervisor.nameOf(*owner) : std::string();
    return {{"op", "control"},
            {"owner", owner ? Json(*owner) : Json(nullptr)},
            {"owner_name", owner_name.empty() ? Json(nullptr) : Json(owner_name)},
            {"you", owner && *owner == client},
            {"observers", std::max(0, clients - (owner_ws ? 1 : 0))}};
  }
  bool tokenRequired() const { return !access.token.empty(); }
  void broadcastControl();

  // A slot for a new connection from `address`: ordinary within the limits, else reserved while
  // reserved slots last, else none (the socket is closed at once).
  std::optional<ConnectionSlot> admit(const std::string& address) {
    std::lock_guard lock(limits_mutex);
    std::size_t& mine = per_address[address];
    if (connections < config.max_connections && mine < config.max_connections_per_address) {
      ++connections;
      ++mine;
      return ConnectionSlot(*this, address, false);
    }
    if (mine == 0) per_address.erase(address);
    if (reserved < config.reserved_connections) {
      ++reserved;
      return ConnectionSlot(*this, address, true);
    }
    ++refused_connections;
    return std::nullopt;
  }
  void release(const std::string& address, bool was_reserved) noexcept {
    std::lock_guard lock(limits_mutex);
    if (was_reserved) {
      --reserved;
      return;
    }
    --connections;
    if (const auto it = per_address.find(address); it != per_address.end() && --it->second == 0) per_address.erase(it);
  }
};

// A new connection's HTTP session (http_session.cpp): requests, and the upgrade to /ws.
void startHttpSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot);
// The WebSocket session an accepted upgrade becomes (ws_session.cpp).
void startWsSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot, http::request<http::string_body> req,
                    bool offered_protocol);

}  // namespace ik6r::server
