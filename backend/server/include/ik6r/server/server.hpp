#pragma once
// The HTTP + WebSocket server (Boost.Beast): static files, REST /api/v1, WebSocket /ws, on one
// port. Connection handling follows Beast's advanced server (strands, limits, timeouts, a
// bounded pipeline), plus what that example leaves out: JSON error replies, a Transfer-Encoding
// rule, Origin/Host/token checks, and a shutdown that holds the arm and closes with 1001.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/motion/supervisor.hpp"
#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::server {

struct ServerConfig {
  std::string bind = "127.0.0.1";
  unsigned short port = 8080;               // 0: ephemeral (see Server::port())
  std::string web_root;                     // empty: no static files
  // The URDF's meshes (GET /robot "meshes"), their `uri` already the URL under /meshes/, and
  // the folder /meshes/ serves them from (--mesh-root; empty: no meshes).
  std::string mesh_root;
  std::vector<urdf::MeshVisual> meshes;
  std::string token;                        // empty: no token required
  std::vector<std::string> allowed_origins; // extra browser origins for /ws and non-GET routes
  double state_rate_hz = 50.0;
  std::string serial_port = "none";         // for /info
  std::string serial_kind = "none";         // none | mock | tty | tcp
  int io_threads = 2;
  std::size_t body_limit = 64 * 1024;       // bytes, API requests
  std::size_t header_limit = 8 * 1024;
  std::size_t ws_message_max = 64 * 1024;
  std::size_t pipeline_limit = 8;
  // Connection limits (docs/safety.md, row L10). Beyond max_connections, or beyond the per-address
  // cap, a connection gets one of reserved_connections slots, which serve only what makes the
  // arm safer or the control holder's own calls (estop, disarm, GET state, a request with the
  // valid lease): so a flood of idle sockets never locks out the e-stop. A connection (or a
  // keep-alive one between requests) that sends no byte within first_byte_timeout is closed,
  // so idle sockets free their slots quickly.
  std::size_t max_connections = 512;
  std::size_t max_connections_per_address = 256;
  std::size_t reserved_connections = 16;
  std::chrono::milliseconds first_byte_timeout{2000};
  std::chrono::seconds read_timeout{10};    // whole request (header + body)
  std::chrono::seconds ws_idle_timeout{10}; // pings at half of it, close at it
  std::chrono::seconds ws_handshake_timeout{10};
  // Where the server reports what it caught and kept serving through (a handler that threw);
  // the library never prints. Null: not reported (the counter in `state` still counts).
  std::function<void(const std::string&)> log;
};

bool isLoopback(const std::string& address) noexcept;

class Server {
 public:
  Server(ServerConfig config, const ArmDescription& arm, Supervisor& supervisor);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and listens; throws std::runtime_error when the address cannot be bound.
  void listen();
  unsigned short port() const noexcept;

  // Serves until shutdown() or, when handle_signals, until SIGINT/SIGTERM (which call shutdown()).
  void run(bool handle_signals);
  // Graceful stop from any thread: the arm holds, WebSockets close with 1001, then run() returns.
  void shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ik6r::server
