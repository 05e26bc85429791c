#include "ik6r/server/server.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <utility>

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "ik6r/server/access.hpp"
#include "ik6r/wire/api.hpp"
#include "ik6r/server/rest_api.hpp"
#include "ik6r/server/ws_api.hpp"
#include "ik6r/wire/state_message.hpp"
#include "ik6r/server/static_files.hpp"

namespace ik6r::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

bool isLoopback(const std::string& address) noexcept {
  boost::system::error_code ec;
  const auto a = net::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

namespace {

constexpr std::size_t kMaxQueuedEvents = 256;  // per WebSocket: beyond this the client is too slow

std::string randomHex(std::size_t bytes) {
  std::random_device rd;
  std::string out;
  static const char* const digits = "0123456789abcdef";
  for (std::size_t i = 0; i < bytes; ++i) {
    const auto b = static_cast<unsigned>(rd() & 0xffu);
    out.push_back(digits[b >> 4]);
    out.push_back(digits[b & 15u]);
  }
  return out;
}

}  // namespace

class WsSession;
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

// Everything a connection needs, shared by all of them.
struct Shared {
  ServerConfig config;
  const ArmDescription& arm;
  Supervisor& supervisor;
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
  std::unordered_map<std::string, std::weak_ptr<WsSession>> sessions;

  Shared(ServerConfig c, const ArmDescription& a, Supervisor& s) : config(std::move(c)), arm(a), supervisor(s) {}

  int wsClients() {
    std::lock_guard lock(sessions_mutex);
    return static_cast<int>(sessions.size());
  }
  std::vector<std::shared_ptr<WsSession>> liveSessions() {
    std::vector<std::shared_ptr<WsSession>> out;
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

ConnectionSlot::~ConnectionSlot() {
  if (shared_ != nullptr) shared_->release(address_, reserved_);
}

// ---------------------------------------------------------------------------------------------
// WebSocket session: one read loop, one write loop, a bounded outgoing queue in which `state`,
// `ik` and `joints`/`jog` frames are latest-wins slots.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot)
      : ws_(std::move(socket)), shared_(shared), slot_(std::move(slot)), id_("ws-" + randomHex(6)) {
    state_.id = id_;
  }

  const std::string& id() const noexcept { return id_; }

  void run(http::request<http::string_body> req, bool offered_protocol) {
    websocket::stream_base::timeout t{};
    t.handshake_timeout = shared_.config.ws_handshake_timeout;
    t.idle_timeout = shared_.config.ws_idle_timeout;
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(shared_.config.ws_message_max);
    ws_.auto_fragment(false);
    ws_.set_option(websocket::stream_base::decorator([offered_protocol](websocket::response_type& res) {
      res.set(http::field::server, "ik6r-server");
      if (offered_protocol) res.set(http::field::sec_websocket_protocol, "ik6r.v1");
    }));
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  // From any thread.
  void post(std::shared_ptr<const std::string> msg) {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable { self->queueEvent(std::move(m)); });
  }
  void postState(std::shared_ptr<const std::string> msg) {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable {
      if (self->pending_state_) ++self->shared_.dropped_state_frames;
      self->pending_state_ = std::move(m);
      self->maybeWrite();
    });
  }
  // Ownership broadcasts: only the newest matters (latest wins, like state).
  void postControl(std::shared_ptr<const std::string> msg) {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable {
      self->pending_control_ = std::move(m);
      self->maybeWrite();
    });
  }
  void postClose() {
    net::post(ws_.get_executor(), [self = shared_from_this()] { self->beginClose(websocket::close_code::going_away); });
  }

 private:
  void onAccept(beast::error_code ec) {
    if (ec) return;
    {
      std::lock_guard lock(shared_.sessions_mutex);
      shared_.sessions[id_] = weak_from_this();
    }
    registered_ = true;
    queueEvent(std::make_shared<const std::string>(shared_.ws->hello(state_, shared_.hello_robot, shared_.config.state_rate_hz)));
    shared_.broadcastControl();
    doRead();
  }

  void doRead() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec) return finish();
    const Clock::time_point received = Clock::now();
    if (!ws_.got_text()) {
      queueEvent(std::make_shared<const std::string>(WsApi::binaryFrameError()));
    } else {
      const std::string text = beast::buffers_to_string(buffer_.data());
      guarded("WebSocket message", [&] { apply(shared_.ws->handle(state_, text, received), received); });
    }
    buffer_.consume(buffer_.size());
    if (!closing_) doRead();
  }

  // The session's net: whatever a handler throws (a client's input is answered long before
  // this; what lands here is a server fault) is counted and logged, the client gets an error
  // frame that cannot itself fail to serialise, and the session keeps reading. The arm is
  // unaffected: nothing here touched the supervisor half-way (its calls take one lock each).
  template <class F>
  void guarded(const char* where, F&& f) noexcept {
    try {
      f();
      return;
    } catch (const std::exception& e) {
      shared_.internalError(std::string(where) + " (" + id_ + ")", e.what());
    } catch (...) {
      shared_.internalError(std::string(where) + " (" + id_ + ")", "an exception that is not std::exception");
    }
    static const auto frame = std::make_shared<const std::string>(
        R"({"op":"error","id":null,"error":{"field":"server","message":"internal error: the message was not executed"}})");
    try {
      queueEvent(frame);
    } catch (...) {
      beginClose(websocket::close_code::internal_error);
    }
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    if (registered_) {
      std::lock_guard lock(shared_.sessions_mutex);
      shared_.sessions.erase(id_);
    }
    shared_.supervisor.clientGone(id_);
    if (registered_ && !shared_.stopping) shared_.broadcastControl();
    events_.clear();
    pending_control_.reset();
    pending_ik_.reset();
    pending_motion_.reset();
    pending_state_.reset();
  }

  // What WsApi produced for one message: events in order, the latest-wins slots, a target to
  // coalesce, and a control broadcast.
  void apply(WsReply r, Clock::time_point received) {
    for (auto& e : r.events) queueEvent(std::make_shared<const std::string>(std::move(e)));
    if (!r.ik.empty()) pending_ik_ = std::make_shared<const std::string>(std::move(r.ik));
    if (!r.motion.empty()) pending_motion_ = std::make_shared<const std::string>(std::move(r.motion));
    if (r.target) acceptTarget(std::move(*r.target), received);
    if (r.control_changed) shared_.broadcastControl();
    maybeWrite();
  }

  // Coalescing: the newest target replaces one that has not been solved yet.
  void acceptTarget(Json msg, Clock::time_point received) {
    if (pending_target_) ++coalesced_targets_;
    pending_target_ = std::move(msg);
    pending_received_ = received;
    if (solve_posted_) return;
    solve_posted_ = true;
    net::post(ws_.get_executor(), [self = shared_from_this()] { self->solvePending(); });
  }

  void solvePending() {
    solve_posted_ = false;
    if (!pending_target_ || finished_) return;
    Json msg = std::move(*pending_target_);
    pending_target_.reset();
    guarded("target", [&] { apply(shared_.ws->solveTarget(state_, msg, pending_received_), pending_received_); });
  }

  void queueEvent(std::shared_ptr<const std::string> msg) {
    if (finished_ || closing_) return;
    if (events_.size() >= kMaxQueuedEvents) {
      // A client that does not read its replies: close rather than grow.
      return beginClose(websocket::close_code::policy_error);
    }
    events_.push_back(std::move(msg));
    maybeWrite();
  }

  void maybeWrite() {
    if (writing_ || finished_) return;
    if (closing_) {
      if (!close_sent_) {
        close_sent_ = true;
        ws_.async_close(close_code_, beast::bind_front_handler(&WsSession::onClose, shared_from_this()));
      }
      return;
    }
    std::shared_ptr<const std::string> next;
    if (!events_.empty()) {
      next = std::move(events_.front());
      events_.pop_front();
    } else if (pending_control_) {
      next = std::move(pending_control_);
    } else if (pending_ik_) {
      next = std::move(pending_ik_);
    } else if (pending_motion_) {
      next = std::move(pending_motion_);
    } else if (pending_state_) {
      next = std::move(pending_state_);
    } else {
      return;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(*next), [self = shared_from_this(), next](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->finish();
      self->maybeWrite();
    });
  }

  void beginClose(websocket::close_code code) {
    if (closing_ || finished_) return;
    closing_ = true;
    close_code_ = code;
    maybeWrite();
  }

  void onClose(beast::error_code) { finish(); }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  Shared& shared_;
  ConnectionSlot slot_;
  const std::string id_;
  bool registered_ = false;
  bool finished_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool close_sent_ = false;
  websocket::close_code close_code_ = websocket::close_code::normal;
  std::deque<std::shared_ptr<const std::string>> events_;
  std::shared_ptr<const std::string> pending_control_;
  std::shared_ptr<const std::string> pending_ik_;
  // `joints` and `jog` replies: latest wins too, but in a slot of their own, so a jog reply
  // never replaces an `ik` reply the client is waiting for (or the other way round).
  std::shared_ptr<const std::string> pending_motion_;
  std::shared_ptr<const std::string> pending_state_;
  std::optional<Json> pending_target_;
  Clock::time_point pending_received_{};
  bool solve_posted_ = false;
  WsSessionState state_;
  std::uint64_t coalesced_targets_ = 0;
};

void Shared::broadcastControl() {
  for (auto& s : liveSessions()) s->postControl(std::make_shared<const std::string>(toWire(controlMessage(s->id()))));
}

// ---------------------------------------------------------------------------------------------
// HTTP session: header first (so Transfer-Encoding and Content-Length are judged before any
// body byte is read), then the body within the limit; up to pipeline_limit queued responses.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot)
      : stream_(std::move(socket)), shared_(shared), slot_(std::move(slot)) {}

  void run() { net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::doRead, shared_from_this())); }

 private:
  void doRead() {
    if (closing_) return;
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(shared_.config.header_limit));
    parser_->body_limit(shared_.config.body_limit);
    if (buffer_.size() > 0) return readHeader();  // a pipelined request already began
    // The first byte of a request (on a new connection, or a keep-alive one between requests)
    // within first_byte_timeout: an idle socket gives its slot back quickly.
    // A reserved slot is for a client that has a request ready (an e-stop): 250 ms at most, so
    // a flood that fills the reserve too holds it only that long.
    stream_.expires_after(slot_.reserved() ? std::min<Clock::duration>(shared_.config.first_byte_timeout, std::chrono::milliseconds(250))
                                           : Clock::duration(shared_.config.first_byte_timeout));
    stream_.async_read_some(buffer_.prepare(4096), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->buffer_.commit(n);
      if (ec) return self->doClose();
      self->readHeader();
    });
  }

  void readHeader() {
    stream_.expires_after(shared_.config.read_timeout);
    http::async_read_header(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::onHeader, shared_from_this()));
  }

  void onHeader(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == net::error::operation_aborted) return doClose();
    if (ec == http::error::body_limit) return fatal(http::status::payload_too_large, "body", "body over " + std::to_string(shared_.config.body_limit) + " bytes");
    if (ec == http::error::header_limit) return fatal(http::status::request_header_fields_too_large, "header", "header over " + std::to_string(shared_.config.header_limit) + " bytes");
    if (ec) return fatal(http::status::bad_request, "request", "malformed HTTP: " + ec.message());
    const auto& req = parser_->get();
    // Request smuggling rules (safety-and-robustness.md 2.1): Boost 1.81 accepts some of these.
    const auto te = req.find(http::field::transfer_encoding);
    if (te != req.end()) {
      const std::string coding = lower(trim(te->value()));
      if (req.count(http::field::transfer_encoding) > 1 || req.count(http::field::content_length) > 0)
        return fatal(http::status::bad_request, "Transfer-Encoding", "Transfer-Encoding together with Content-Length is refused");
      if (coding != "chunked") return fatal(http::status::bad_request, "Transfer-Encoding", "only chunked is accepted");
      if (req.version() < 11) return fatal(http::status::bad_request, "Transfer-Encoding", "Transfer-Encoding needs HTTP/1.1");
    }
    if (req.count(http::field::content_length) > 1) return fatal(http::status::bad_request, "Content-Length", "given twice");
    if (const auto cl = parser_->content_length(); cl && *cl > shared_.config.body_limit)
      return fatal(http::status::payload_too_large, "body", "body over " + std::to_string(shared_.config.body_limit) + " bytes");
    if (websocket::is_upgrade(req)) return upgrade();
    if (parser_->is_done()) return onRead({}, 0);
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec == beast::error::timeout || ec == net::error::operation_aborted) return doClose();
    if (ec == http::error::body_limit) return fatal(http::status::payload_too_large, "body", "body over " + std::to_string(shared_.config.body_limit) + " bytes");
    if (ec) return fatal(http::status::bad_request, "request", "malformed HTTP: " + ec.message());
    http::request<http::string_body> req = parser_->release();
    queueWrite(guardedHandle(req));
    if (queue_.size() < shared_.config.pipeline_limit) doRead();
  }

  // The HTTP session's net (as WsSession::guarded): a route that throws is a 500 for this
  // request, counted and logged, and the server keeps serving. Client input never lands here.
  http::message_generator guardedHandle(const http::request<http::string_body>& req) {
    if (slot_.reserved()) closing_ = true;  // one request per reserved slot, then it is free again
    const char* what = "an exception that is not std::exception";
    try {
      return handle(req);
    } catch (const std::exception& e) {
      shared_.internalError(std::string("HTTP ") + std::string(req.method_string()) + " " +
                                std::string(stripQuery(req.target())), e.what());
    } catch (...) {
      shared_.internalError("HTTP request", what);
    }
    http::response<http::string_body> res{http::status::internal_server_error, req.version()};
    res.set(http::field::content_type, "application/json");
    res.body() = R"({"error":{"field":"server","message":"internal error: the request was not executed"}})";
    return finish(std::move(res), req);
  }

  // A reply that ends the connection (the parser state is unknown after an error).
  void fatal(http::status status, const std::string& field, const std::string& message) {
    closing_ = true;
    http::response<http::string_body> res{status, 11};
    res.set(http::field::server, "ik6r-server");
    res.set(http::field::content_type, "application/json");
    res.set(http::field::connection, "close");
    res.keep_alive(false);
    res.body() = toWire(errorJson(field, message));
    res.prepare_payload();
    queueWrite(http::message_generator(std::move(res)));
  }

  void queueWrite(http::message_generator msg) {
    queue_.push_back(std::move(msg));
    if (queue_.size() == 1) doWrite();
  }

  void doWrite() {
    // tcp_stream::expires_after only re-arms the timer of an operation that is not pending:
    // a read started while a write was in flight left the write deadline at its first value,
    // which closed busy keep-alive connections after 10 s. Each write gets its own deadline.
    stream_.expires_after(shared_.config.read_timeout);
    const bool keep_alive = queue_.front().keep_alive() && !shared_.stopping;
    beast::async_write(stream_, std::move(queue_.front()),
                       beast::bind_front_handler(&HttpSession::onWrite, shared_from_this(), keep_alive));
  }

  void onWrite(bool keep_alive, beast::error_code ec, std::size_t) {
    if (ec) return doClose();
    if (!keep_alive) return doClose();
    const bool was_full = queue_.size() >= shared_.config.pipeline_limit;
    queue_.pop_front();
    if (!queue_.empty()) doWrite();
    if (was_full) doRead();
  }

  void doClose() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (!closing_) return;
    // After an error reply the client may still be sending (a 10 MB body): read and drop it
    // for a moment, so that closing with unread data (an RST) does not destroy our reply.
    drain_.resize(16 * 1024);
    stream_.expires_after(std::chrono::seconds(2));
    drainSome();
  }

  void drainSome() {
    stream_.async_read_some(net::buffer(drain_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->drained_ += n;
      if (ec || self->drained_ > 64u * 1024 * 1024) return;
      self->drainSome();
    });
  }

  template <class Body>
  http::message_generator finish(http::response<Body>&& res, const http::request<http::string_body>& req) {
    res.set(http::field::server, "ik6r-server");
    res.keep_alive(req.keep_alive() && !closing_);
    res.prepare_payload();
    return http::message_generator(std::move(res));
  }

  http::message_generator jsonReply(const http::request<http::string_body>& req, unsigned status, const Json& body,
                                    const std::string& allow = "") {
    http::response<http::string_body> res{static_cast<http::status>(status), req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    if (!allow.empty()) res.set(http::field::allow, allow);
    try {
      requireFinite(body);
      if (req.method() != http::verb::head) res.body() = toWire(body);
    } catch (const std::exception& e) {
      res.result(http::status::internal_server_error);
      res.body() = toWire(errorJson("reply", e.what()));
    }
    return finish(std::move(res), req);
  }

  http::message_generator textReply(const http::request<http::string_body>& req, unsigned status, const std::string& json) {
    http::response<http::string_body> res{static_cast<http::status>(status), req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    if (req.method() != http::verb::head) res.body() = json;
    return finish(std::move(res), req);
  }

  static std::optional<std::string_view> header(const http::request<http::string_body>& req, http::field f) {
    const auto it = req.find(f);
    return it == req.end() ? std::nullopt : std::optional<std::string_view>(it->value());
  }
  bool tokenOk(const http::request<http::string_body>& req) const {
    return tokenAccepted(shared_.access, header(req, http::field::authorization), header(req, http::field::cookie),
                         header(req, http::field::sec_websocket_protocol));
  }
  std::optional<AccessRefusal> guard(const http::request<http::string_body>& req, bool state_changing) const {
    return hostOriginRefusal(shared_.access, header(req, http::field::host), header(req, http::field::origin), state_changing);
  }

  void upgrade() {
    http::request<http::string_body> req = parser_->release();
    const std::string_view path = stripQuery(req.target());
    auto reject = [&](unsigned status, const std::string& field, const std::string& message) {
      closing_ = true;
      queueWrite(jsonReply(req, status, errorJson(field, message)));
    };
    if (path != "/ws") return reject(404, "path", "WebSocket endpoint is /ws");
    if (auto g = guard(req, true)) return reject(g->status, g->field, g->message);
    const auto origin = req.find(http::field::origin);
    if (origin == req.end() && shared_.tokenRequired() && !tokenOk(req))
      return reject(401, "token", "a client without Origin needs the token");
    if (!tokenOk(req)) return reject(401, "token", "missing or wrong token");
    const SubprotocolOffer offer = parseSubprotocols(header(req, http::field::sec_websocket_protocol).value_or(""));
    if (!offer.v1 && offer.other) return reject(400, "Sec-WebSocket-Protocol", "subprotocol ik6r.v1 required");
    const bool offered = offer.v1;
    if (shared_.stopping) return reject(503, "server", "shutting down");
    if (slot_.reserved()) return reject(503, "server", "at its connection limit: a reserved slot takes no WebSocket");
    stream_.expires_never();  // the WebSocket has its own timeouts
    std::make_shared<WsSession>(stream_.release_socket(), shared_, std::move(slot_))->run(std::move(req), offered);
  }

  bool reservedMayServe(const RestRequest& r) const {
    if (r.method == "POST" && (r.path == "/api/v1/estop" || r.path == "/api/v1/disarm")) return true;
    if (r.method == "GET" && r.path == "/api/v1/state") return true;
    return shared_.rest->actsAsHolder(r);
  }

  http::message_generator handle(const http::request<http::string_body>& req) {
    const std::string_view target = req.target();
    const std::string_view path = stripQuery(target);
    const bool get = req.method() == http::verb::get || req.method() == http::verb::head;
    if (auto g = guard(req, !get)) return jsonReply(req, g->status, errorJson(g->field, g->message));

    if (RestApi::isApiPath(path)) {
      if (!RestApi::isPublicPath(path) && !tokenOk(req)) return jsonReply(req, 401, errorJson("token", "missing or wrong token"));
      if (req.method() == http::verb::post && !req.body().empty()) {
        const auto ct = req.find(http::field::content_type);
        const std::string type = ct == req.end() ? "" : lower(trim(ct->value().substr(0, ct->value().find(';'))));
        if (type != "application/json")
          return jsonReply(req, 415, errorJson("Content-Type", "must be application/json"));
      }
      RestRequest r;
      r.method = req.method_string();
      r.path = path;
      r.body = req.body();
      if (const auto c = req.find("X-Ik6r-Client"); c != req.end()) r.client = restClient(c->value());
      if (const auto l = req.find("X-Ik6r-Lease"); l != req.end()) r.lease = std::string(trim(l->value()));
      if (slot_.reserved() && !reservedMayServe(r)) {
        closing_ = true;
        return jsonReply(req, 503, errorJson("server", "at its connection limit: this slot serves only estop, disarm, "
                                                        "GET state and the control holder's calls"));
      }
      const RestReply reply = shared_.rest->handle(r);
      if (!reply.text.empty()) return textReply(req, reply.status, reply.text);
      return jsonReply(req, reply.status, reply.body, reply.allow);
    }
    if (slot_.reserved()) {
      closing_ = true;
      return jsonReply(req, 503, errorJson("server", "at its connection limit: this slot serves only estop, disarm, "
                                                      "GET state and the control holder's calls"));
    }
    if (shared_.config.web_root.empty()) return jsonReply(req, 404, errorJson("path", "no such route (no --web-root)"));
    if (!get) return jsonReply(req, 405, errorJson("method", "static files: use GET"), "GET, HEAD");
    const auto file = resolveStaticPath(shared_.config.web_root, target);
    if (!file) return jsonReply(req, 404, errorJson("path", "not found"));
    beast::error_code ec;
    http::file_body::value_type body;
    body.open(file->c_str(), beast::file_mode::scan, ec);
    if (ec) return jsonReply(req, 404, errorJson("path", "not readable"));
    const auto size = body.size();
    http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                        std::make_tuple(http::status::ok, req.version())};
    res.set(http::field::content_type, std::string(mimeType(*file)));
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    // The page may be opened as /?token=T: keep the token in a cookie, never in the URL.
    if (shared_.tokenRequired())
      if (const auto t = queryValue(target, "token"); t && sameSecret(*t, shared_.config.token))
        res.set(http::field::set_cookie, "ik6r_token=" + shared_.config.token + "; Path=/; HttpOnly; SameSite=Strict");
    if (req.method() == http::verb::head) {
      http::response<http::empty_body> head{http::status::ok, req.version()};
      head.set(http::field::content_type, std::string(mimeType(*file)));
      head.content_length(size);
      head.set(http::field::server, "ik6r-server");
      head.keep_alive(req.keep_alive());
      return http::message_generator(std::move(head));
    }
    res.content_length(size);
    res.set(http::field::server, "ik6r-server");
    res.keep_alive(req.keep_alive());
    return http::message_generator(std::move(res));
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  Shared& shared_;
  ConnectionSlot slot_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::deque<http::message_generator> queue_;
  bool closing_ = false;
  std::vector<char> drain_;
  std::size_t drained_ = 0;
};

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
          std::make_shared<HttpSession>(std::move(socket), shared, std::move(*slot))->run();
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
  s.rest = std::make_unique<RestApi>(arm, supervisor, std::move(info), [&s] { return s.stateContext(0); });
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
