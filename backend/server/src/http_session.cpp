// The HTTP session: it only moves bytes. RestApi answers /api/v1; the session enforces the
// limits (header, body, pipeline, reserved slots), the smuggling rules, access, and serves files.
#include <deque>
#include <exception>
#include <tuple>

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "ik6r/server/static_files.hpp"
#include "shared.hpp"

namespace ik6r::server {
namespace websocket = beast::websocket;
namespace {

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
    // Request smuggling rules (docs/safety.md section 2, "Which Boost"): Boost 1.81 accepts some
    // of these.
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

  // The HTTP session's last-resort net (as WsSession::guarded), for an allocation failure or a
  // bug, not the error path: a client's bad input and a reply that cannot be sent are answers
  // the routes return. A route that throws is a 500 for this request, counted and logged, and
  // the server keeps serving.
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

  // Keep-alive, and for how long an idle connection stays open (doRead's first-byte timeout):
  // a client that knows it (node's fetch does) never reuses a socket the server is closing.
  template <class Message>
  void keepAlive(Message& res, const http::request<http::string_body>& req) const {
    res.set(http::field::server, "ik6r-server");
    res.keep_alive(req.keep_alive() && !closing_);
    if (res.keep_alive())
      res.set(http::field::keep_alive,
              "timeout=" + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(shared_.config.first_byte_timeout).count()));
  }

  template <class Body>
  http::message_generator finish(http::response<Body>&& res, const http::request<http::string_body>& req) {
    keepAlive(res, req);
    res.prepare_payload();
    return http::message_generator(std::move(res));
  }

  http::message_generator jsonReply(const http::request<http::string_body>& req, unsigned status, const Json& body,
                                    const std::string& allow = "") {
    http::response<http::string_body> res{static_cast<http::status>(status), req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    if (!allow.empty()) res.set(http::field::allow, allow);
    if (!allFinite(body)) {
      res.result(http::status::internal_server_error);
      res.body() = toWire(errorJson(nonFiniteReply()));
    } else if (req.method() != http::verb::head) {
      res.body() = toWire(body);
    }
    return finish(std::move(res), req);
  }

  http::message_generator textReply(const http::request<http::string_body>& req, unsigned status, const std::string& text,
                                    const std::string& content_type = "application/json") {
    http::response<http::string_body> res{static_cast<http::status>(status), req.version()};
    res.set(http::field::content_type, content_type);
    res.set(http::field::cache_control, "no-store");
    if (req.method() != http::verb::head) res.body() = text;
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
    startWsSession(stream_.release_socket(), shared_, std::move(slot_), std::move(req), offered);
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
      if (!reply.text.empty()) return textReply(req, reply.status, reply.text, reply.content_type);
      return jsonReply(req, reply.status, reply.body, reply.allow);
    }
    if (slot_.reserved()) {
      closing_ = true;
      return jsonReply(req, 503, errorJson("server", "at its connection limit: this slot serves only estop, disarm, "
                                                      "GET state and the control holder's calls"));
    }
    // The URDF's meshes, under --mesh-root and never outside it.
    if (path.substr(0, 8) == "/meshes/") {
      if (!get) return jsonReply(req, 405, errorJson("method", "meshes: use GET"), "GET, HEAD");
      if (shared_.config.mesh_root.empty()) return jsonReply(req, 404, errorJson("path", "no meshes (no --mesh-root)"));
      return fileReply(req, resolveStaticPath(shared_.config.mesh_root, target.substr(7)));
    }
    if (shared_.config.web_root.empty()) return jsonReply(req, 404, errorJson("path", "no such route (no --web-root)"));
    if (!get) return jsonReply(req, 405, errorJson("method", "static files: use GET"), "GET, HEAD");
    return fileReply(req, resolveStaticPath(shared_.config.web_root, target));
  }

  // A file of the page or a mesh (resolved under its root by resolveStaticPath), or a 404.
  http::message_generator fileReply(const http::request<http::string_body>& req, const std::optional<std::filesystem::path>& file) {
    const std::string_view target = req.target();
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
      keepAlive(head, req);
      return http::message_generator(std::move(head));
    }
    res.content_length(size);
    keepAlive(res, req);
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


}  // namespace

void startHttpSession(tcp::socket&& socket, Shared& shared, ConnectionSlot slot) {
  std::make_shared<HttpSession>(std::move(socket), shared, std::move(slot))->run();
}

}  // namespace ik6r::server
