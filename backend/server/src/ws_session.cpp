// The WebSocket session: it only moves bytes. WsApi answers each text frame; the session keeps
// the order of events, the latest-wins slots, and the coalescing of targets.
#include <deque>
#include <exception>

#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "shared.hpp"

namespace ik6r::server {
namespace websocket = beast::websocket;
namespace {

// ---------------------------------------------------------------------------------------------
// WebSocket session: one read loop, one write loop, a bounded outgoing queue in which `state`,
// `ik` and `joints`/`jog` frames are latest-wins slots.
class WsSession final : public WsPeer, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot)
      : ws_(std::move(socket)), shared_(shared), slot_(std::move(slot)), id_("ws-" + randomHex(6)) {
    state_.id = id_;
  }

  const std::string& id() const noexcept override { return id_; }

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
  void post(std::shared_ptr<const std::string> msg) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable { self->queueEvent(std::move(m)); });
  }
  void postState(std::shared_ptr<const std::string> msg) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable {
      if (self->pending_state_) ++self->shared_.dropped_state_frames;
      self->pending_state_ = std::move(m);
      self->maybeWrite();
    });
  }
  // Ownership broadcasts: only the newest matters (latest wins, like state).
  void postControl(std::shared_ptr<const std::string> msg) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(msg)]() mutable {
      self->pending_control_ = std::move(m);
      self->maybeWrite();
    });
  }
  void postClose() override {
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

  // The session's last-resort net, for an allocation failure or a bug, not the error path (a
  // client's bad input and a reply that cannot be sent are frames WsApi returns): whatever a
  // handler throws is counted and logged, the client gets an error frame that cannot itself
  // fail to serialise, and the session keeps reading. The arm is unaffected: nothing here
  // touched the supervisor half-way (its calls take one lock each).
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

}  // namespace

void startWsSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot, http::request<http::string_body> req,
                    bool offered_protocol) {
  std::make_shared<WsSession>(std::move(socket), shared, std::move(slot))->run(std::move(req), offered_protocol);
}

}  // namespace ik6r::server
