#include "ik6r/server/access.hpp"

#include <algorithm>
#include <cctype>

namespace ik6r::server {
namespace {

// Calls f(item) for each comma-separated, trimmed item of a header list.
template <class F>
void forEachListItem(std::string_view list, F&& f) {
  while (!list.empty()) {
    const auto comma = list.find(',');
    f(trim(list.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
}

}  // namespace

bool sameSecret(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff = static_cast<unsigned char>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string_view stripQuery(std::string_view target) {
  const auto q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

std::optional<std::string> cookieValue(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view part = trim(header.substr(0, semi));
    const auto eq = part.find('=');
    if (eq != std::string_view::npos && part.substr(0, eq) == name) return std::string(part.substr(eq + 1));
    if (semi == std::string_view::npos) break;
    header.remove_prefix(semi + 1);
  }
  return std::nullopt;
}

std::optional<std::string> queryValue(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    std::string_view part = rest.substr(0, amp);
    const auto eq = part.find('=');
    if (eq != std::string_view::npos && part.substr(0, eq) == name) return std::string(part.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

std::string restClient(std::string_view header) {
  if (header.empty() || header.size() > 64) return "rest";
  for (const char c : header)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) return "rest";
  return "rest:" + std::string(header);
}

bool tokenAccepted(const AccessPolicy& p, std::optional<std::string_view> authorization,
                   std::optional<std::string_view> cookie, std::optional<std::string_view> subprotocols) {
  if (p.token.empty()) return true;
  if (authorization) {
    const std::string_view v = *authorization;
    if (v.size() > 7 && lower(v.substr(0, 7)) == "bearer " && sameSecret(trim(v.substr(7)), p.token)) return true;
  }
  if (cookie)
    if (const auto t = cookieValue(*cookie, "ik6r_token"); t && sameSecret(*t, p.token)) return true;
  bool found = false;
  if (subprotocols)
    forEachListItem(*subprotocols, [&](std::string_view item) {
      if (item.substr(0, 11) == "ik6r.token." && sameSecret(item.substr(11), p.token)) found = true;
    });
  return found;
}

std::optional<AccessRefusal> hostOriginRefusal(const AccessPolicy& p, std::optional<std::string_view> host,
                                               std::optional<std::string_view> origin, bool state_changing) {
  const auto listed = [](const std::vector<std::string>& list, std::string_view v) {
    return std::find(list.begin(), list.end(), lower(v)) != list.end();
  };
  if (!host || (!p.hosts.empty() && !listed(p.hosts, *host)))
    return AccessRefusal{421, "Host", "Host is not one of this server's names"};
  // Same origin (the page this server served, under whatever name the Host allowlist or, off
  // loopback, the token admits) is fine.
  if (state_changing && origin && !listed(p.origins, *origin) && lower(*origin) != "http://" + lower(*host))
    return AccessRefusal{403, "Origin", "Origin " + std::string(*origin) + " is not allowed"};
  return std::nullopt;
}

SubprotocolOffer parseSubprotocols(std::string_view list) {
  SubprotocolOffer o;
  forEachListItem(list, [&](std::string_view item) {
    if (item == "ik6r.v1") o.v1 = true;
    else if (item.substr(0, 11) != "ik6r.token.") o.other = true;
  });
  return o;
}

}  // namespace ik6r::server
