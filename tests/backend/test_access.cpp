#include "ik6r/server/access.hpp"

#include <gtest/gtest.h>

using namespace ik6r::server;

namespace {

AccessPolicy loopback(const std::string& token = "") {
  AccessPolicy p;
  p.token = token;
  p.origins = {"http://127.0.0.1:8080", "http://localhost:8080"};
  p.hosts = {"127.0.0.1:8080", "localhost:8080"};
  return p;
}

TEST(Access, TokenFromHeaderCookieOrSubprotocol) {
  EXPECT_TRUE(tokenAccepted(loopback(), std::nullopt, std::nullopt, std::nullopt));  // none required
  const AccessPolicy p = loopback("s3cret");
  EXPECT_FALSE(tokenAccepted(p, std::nullopt, std::nullopt, std::nullopt));
  EXPECT_TRUE(tokenAccepted(p, "Bearer s3cret", std::nullopt, std::nullopt));
  EXPECT_TRUE(tokenAccepted(p, "bearer  s3cret ", std::nullopt, std::nullopt));
  EXPECT_FALSE(tokenAccepted(p, "Bearer s3cre", std::nullopt, std::nullopt));
  EXPECT_FALSE(tokenAccepted(p, "Basic s3cret", std::nullopt, std::nullopt));
  EXPECT_TRUE(tokenAccepted(p, std::nullopt, "a=1; ik6r_token=s3cret", std::nullopt));
  EXPECT_FALSE(tokenAccepted(p, std::nullopt, "ik6r_token=other", std::nullopt));
  EXPECT_TRUE(tokenAccepted(p, std::nullopt, std::nullopt, "ik6r.v1, ik6r.token.s3cret"));
  EXPECT_FALSE(tokenAccepted(p, std::nullopt, std::nullopt, "ik6r.v1, ik6r.token.s3cret2"));
}

TEST(Access, HostAndOriginRules) {
  const AccessPolicy p = loopback();
  EXPECT_FALSE(hostOriginRefusal(p, "127.0.0.1:8080", std::nullopt, true));
  EXPECT_FALSE(hostOriginRefusal(p, "LOCALHOST:8080", "http://localhost:8080", true));
  const auto host = hostOriginRefusal(p, "evil.example:8080", std::nullopt, false);
  ASSERT_TRUE(host);
  EXPECT_EQ(host->status, 421u);
  EXPECT_EQ(host->field, "Host");
  EXPECT_EQ(hostOriginRefusal(p, std::nullopt, std::nullopt, false)->status, 421u);
  const auto origin = hostOriginRefusal(p, "127.0.0.1:8080", "http://evil.example", true);
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->status, 403u);
  EXPECT_FALSE(hostOriginRefusal(p, "127.0.0.1:8080", "http://evil.example", false));  // a GET
  // Off loopback (no Host list): the page's own origin is the Host's.
  AccessPolicy off = p;
  off.hosts.clear();
  EXPECT_FALSE(hostOriginRefusal(off, "robot.lab:8080", "http://robot.lab:8080", true));
  EXPECT_TRUE(hostOriginRefusal(off, "robot.lab:8080", "http://other.lab:8080", true));
}

TEST(Access, SubprotocolsQueriesCookiesAndNames) {
  EXPECT_TRUE(parseSubprotocols("ik6r.v1").v1);
  EXPECT_FALSE(parseSubprotocols("ik6r.v1, ik6r.token.x").other);
  EXPECT_TRUE(parseSubprotocols("chat").other);
  EXPECT_FALSE(parseSubprotocols("").v1);
  EXPECT_EQ(queryValue("/?a=1&token=T&b", "token"), "T");
  EXPECT_FALSE(queryValue("/index.html", "token"));
  EXPECT_EQ(cookieValue(" x=1 ;ik6r_token=abc", "ik6r_token"), "abc");
  EXPECT_EQ(stripQuery("/ws?token=1#x"), "/ws");
  EXPECT_EQ(restClient("script-1.a_b"), "rest:script-1.a_b");
  EXPECT_EQ(restClient("ws-123 x"), "rest");
  EXPECT_EQ(restClient(std::string(65, 'a')), "rest");
  EXPECT_TRUE(sameSecret("abc", "abc"));
  EXPECT_FALSE(sameSecret("abc", "abd"));
  EXPECT_FALSE(sameSecret("abc", "ab"));
}

}  // namespace
