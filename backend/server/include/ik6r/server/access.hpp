#pragma once
// Who may talk to the server: the token, the Host allowlist (against DNS rebinding on a
// loopback binding), the Origin allowlist (for browsers), and the WebSocket subprotocol list.
// Pure functions of header values, so each rule is unit-tested apart from the sessions.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ik6r::server {

// Constant-time comparison: a secret (token, lease) must not leak through timing.
bool sameSecret(std::string_view a, std::string_view b) noexcept;

std::string lower(std::string_view s);
std::string_view trim(std::string_view s);
std::string_view stripQuery(std::string_view target);  // the path without ?query or #fragment
std::optional<std::string> cookieValue(std::string_view header, std::string_view name);
std::optional<std::string> queryValue(std::string_view target, std::string_view name);

// The control identity of a REST caller: "rest", or "rest:NAME" for an X-Ik6r-Client header of
// up to 64 of [A-Za-z0-9._-]. The prefix keeps a REST call from taking a WebSocket session's
// identity ("ws-...").
std::string restClient(std::string_view header);

struct AccessPolicy {
  std::string token;                 // empty: none required
  std::vector<std::string> origins;  // allowed browser origins, lower case
  std::vector<std::string> hosts;    // allowed Host values, lower case; empty: any (off loopback)
};

// The token from "Authorization: Bearer T", the ik6r_token cookie, or (WebSocket) an offered
// subprotocol "ik6r.token.T". True when none is required.
bool tokenAccepted(const AccessPolicy& p, std::optional<std::string_view> authorization,
                   std::optional<std::string_view> cookie, std::optional<std::string_view> subprotocols);

struct AccessRefusal {
  unsigned status;    // 421 Host, 403 Origin
  std::string field;  // "Host" or "Origin"
  std::string message;
};
// The Host must be one of the server's names; on a state-changing request (and the WebSocket
// upgrade) a browser's Origin must be allowed or the page's own (http:// + Host).
std::optional<AccessRefusal> hostOriginRefusal(const AccessPolicy& p, std::optional<std::string_view> host,
                                               std::optional<std::string_view> origin, bool state_changing);

// Sec-WebSocket-Protocol: whether ik6r.v1 is offered, and whether anything but ik6r.v1 and
// ik6r.token.* is (then ik6r.v1 is required).
struct SubprotocolOffer {
  bool v1 = false;
  bool other = false;
};
SubprotocolOffer parseSubprotocols(std::string_view list);

}  // namespace ik6r::server
