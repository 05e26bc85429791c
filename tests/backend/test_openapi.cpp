#include "ik6r/wire/openapi.hpp"

#include <set>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "fake_arm_driver.hpp"
#include "ik6r/server/rest_api.hpp"
#include "ik6r/wire/shape_writers.hpp"

using namespace ik6r;
using namespace ik6r::server;

namespace {

constexpr std::string_view kSchemaPrefix = "#/components/schemas/";

// Why `v` does not fit `schema` ("" when it fits), for the subset of OpenAPI 3.0 the document
// uses: $ref, allOf, type, enum, nullable, properties, required, items, minItems, maxItems. An object
// whose schema lists properties may carry no other key: a member the writers add must be
// documented.
std::string misfit(const Json& doc, const Json& schema, const Json& v, const std::string& at) {
  if (v.is_null() && schema.value("nullable", false)) return "";
  if (const auto r = schema.find("$ref"); r != schema.end()) {
    const std::string name = r->get<std::string>().substr(kSchemaPrefix.size());
    const Json& schemas = doc["components"]["schemas"];
    if (!schemas.contains(name)) return at + ": no schema " + name;
    return misfit(doc, schemas[name], v, at);
  }
  if (v.is_null()) return schema.value("nullable", false) ? "" : at + ": null where the schema allows none";
  if (const auto all = schema.find("allOf"); all != schema.end())
    for (const Json& s : *all)
      if (std::string why = misfit(doc, s, v, at); !why.empty()) return why;
  if (const auto e = schema.find("enum"); e != schema.end()) {
    for (const Json& x : *e)
      if (x == v) return "";
    return at + ": " + v.dump() + " is not in " + e->dump();
  }
  const std::string type = schema.value("type", schema.contains("properties") ? "object" : "");
  if (type == "number" && !v.is_number()) return at + ": not a number";
  if (type == "integer" && !v.is_number_integer()) return at + ": not an integer";
  if (type == "boolean" && !v.is_boolean()) return at + ": not a boolean";
  if (type == "string" && !v.is_string()) return at + ": not a string";
  if (type == "array") {
    if (!v.is_array()) return at + ": not an array";
    if (v.size() < schema.value("minItems", std::size_t{0})) return at + ": too few items";
    if (v.size() > schema.value("maxItems", v.size())) return at + ": too many items";
    if (const auto items = schema.find("items"); items != schema.end())
      for (std::size_t i = 0; i < v.size(); ++i)
        if (std::string why = misfit(doc, *items, v[i], at + "[" + std::to_string(i) + "]"); !why.empty()) return why;
  }
  if (type == "object") {
    if (!v.is_object()) return at + ": not an object";
    for (const Json& k : schema.value("required", Json::array()))
      if (!v.contains(k.get<std::string>())) return at + ": no " + k.get<std::string>();
    if (const auto props = schema.find("properties"); props != schema.end())
      for (const auto& [k, x] : v.items()) {
        if (!props->contains(k)) return at + "." + k + ": not in the schema";
        if (std::string why = misfit(doc, (*props)[k], x, at + "." + k); !why.empty()) return why;
      }
  }
  return "";
}

Json schemaRef(const char* name) { return {{"$ref", std::string(kSchemaPrefix) + name}}; }

class OpenApiTest : public ::testing::Test {
 protected:
  OpenApiTest()
      : arm(paperArmDescription()),
        sup(arm, &driver, {}),
        api(arm, sup, Json{{"version", "test"}}, [] { return StateContext{}; }, {},
            [] { return RestApi::TextAnswer{202, R"({"state":"computing","done":0,"total":1})"}; }),
        doc(openApiDocument(arm, "test")) {
    driver.setPresent({0, 1.2, 1.5, 0, 0.4, 0});
  }
  RestReply call(std::string_view method, std::string_view path, const std::string& body = "", const std::string& lease = "") {
    RestRequest r;
    r.method = method;
    r.path = path;
    r.body = body;
    r.lease = lease;
    return api.handle(r);
  }
  std::string misfitOf(const char* schema, const Json& v) { return misfit(doc, schemaRef(schema), v, schema); }
  // The body a route answers with, against the schema the document gives for `status`.
  std::string replyMisfit(const char* method, const char* path, const RestReply& reply) {
    const Json& content = doc["paths"][path][method]["responses"][std::to_string(reply.status)]["content"];
    if (!content.contains("application/json")) return std::string(path) + ": no JSON schema for " + std::to_string(reply.status);
    return misfit(doc, content["application/json"]["schema"], reply.body, path);
  }

  ArmDescription arm;
  test::FakeArmDriver driver;
  Supervisor sup;
  RestApi api;
  Json doc;
};

TEST_F(OpenApiTest, ParsesBackAndEveryRefResolves) {
  EXPECT_EQ(Json::parse(toWire(doc)), doc);
  EXPECT_EQ(doc["openapi"], "3.0.3");
  EXPECT_EQ(doc["info"]["version"], "test");
  int refs = 0;
  std::function<void(const Json&, const std::string&)> walk = [&](const Json& j, const std::string& at) {
    if (j.is_object())
      for (const auto& [k, v] : j.items()) {
        if (k == "$ref") {
          ++refs;
          const std::string name = v.get<std::string>();
          ASSERT_EQ(name.rfind(kSchemaPrefix, 0), 0u) << at;
          EXPECT_TRUE(doc["components"]["schemas"].contains(name.substr(kSchemaPrefix.size()))) << at << ": " << name;
        }
        walk(v, at + "." + k);
      }
    else if (j.is_array())
      for (const Json& v : j) walk(v, at);
  };
  walk(doc, "");
  EXPECT_GT(refs, 20);
}

TEST_F(OpenApiTest, ListsExactlyTheRoutesTheServerAnswers) {
  std::set<std::pair<std::string, std::string>> documented, served;
  for (const auto& [path, ops] : doc["paths"].items())
    for (const auto& [method, op] : ops.items()) documented.emplace(method, path);
  for (const RestRoute& r : kRestRoutes) {
    std::string method(r.method);
    for (char& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    served.emplace(method, std::string(r.path));
  }
  EXPECT_EQ(documented, served);
  // Each is answered (no 404 "no such route", no 405) and refuses the other method.
  for (const RestRoute& r : kRestRoutes) {
    const RestReply reply = call(r.method, r.path);
    EXPECT_NE(reply.status, 405u) << r.path;
    EXPECT_FALSE(reply.status == 404u && reply.body.dump().find("no such route") != std::string::npos) << r.path;
    const RestReply other = call(r.method == "GET" ? "POST" : "GET", r.path);
    EXPECT_EQ(other.status, 405u) << r.path;
    EXPECT_EQ(other.allow, r.method) << r.path;
  }
  EXPECT_EQ(call("GET", "/api/v1/nothing").status, 404u);
  EXPECT_EQ(call("HEAD", "/api/v1/info").status, 200u);
}

TEST_F(OpenApiTest, EveryReplyFitsItsDocumentedSchema) {
  // (GET /info is the server's own object, given to RestApi whole: test_openapi.py checks it.)
  for (const char* path : {"/api/v1/robot", "/api/v1/state"})
    EXPECT_EQ(replyMisfit("get", path, call("GET", path)), "");
  // The document's own request examples, and an unreachable pose (approximate_pose).
  for (const char* path : {"/api/v1/ik", "/api/v1/fk"}) {
    const Json example = doc["paths"][path]["post"]["requestBody"]["content"]["application/json"]["example"];
    const RestReply reply = call("POST", path, example.dump());
    EXPECT_EQ(reply.status, 200u) << path;
    EXPECT_EQ(replyMisfit("post", path, reply.text.empty() ? reply : RestReply{reply.status, Json::parse(reply.text), "", ""}), "");
  }
  const RestReply far = call("POST", "/api/v1/ik", R"({"pose":{"position":{"x":3,"y":0,"z":0.4},"rpy":{"roll":0,"pitch":0,"yaw":0}}})");
  const Json far_body = Json::parse(far.text);
  ASSERT_TRUE(far_body.contains("approximate_pose"));
  EXPECT_EQ(misfitOf("IkReply", far_body), "");
  EXPECT_EQ(replyMisfit("post", "/api/v1/ik", call("POST", "/api/v1/ik", R"({"pose":{}})")), "");  // 400 Error
  // Control, arming and a move, each reply against its schema.
  const RestReply control = call("POST", "/api/v1/control/request");
  EXPECT_EQ(replyMisfit("post", "/api/v1/control/request", control), "");
  const std::string lease = control.body.value("lease", "");
  EXPECT_EQ(replyMisfit("post", "/api/v1/arm", call("POST", "/api/v1/arm", "", lease)), "");
  const RestReply move = call("POST", "/api/v1/move", R"({"joint_state":{"position":[0,1.2,1.5,0,0.4,0.1]}})", lease);
  EXPECT_EQ(move.status, 202u) << move.body;
  EXPECT_EQ(replyMisfit("post", "/api/v1/move", move), "");
  EXPECT_EQ(replyMisfit("post", "/api/v1/disarm", call("POST", "/api/v1/disarm")), "");
  EXPECT_EQ(replyMisfit("post", "/api/v1/estop", call("POST", "/api/v1/estop")), "");
  EXPECT_EQ(replyMisfit("post", "/api/v1/arm", call("POST", "/api/v1/arm", "", lease)), "");  // 423 Refusal
  EXPECT_EQ(replyMisfit("post", "/api/v1/control/release", call("POST", "/api/v1/control/release", "", lease)), "");
}

TEST_F(OpenApiTest, EveryShapeTheWritersWriteHasItsSchema) {
  const Joints<double> q{0.2, 1.3, 1.7, 0.4, 0.6, -0.3};
  EXPECT_EQ(misfitOf("Pose", poseJson(forward(arm.arm, q))), "");
  EXPECT_EQ(misfitOf("JointState", jointStateJson(arm, q)), "");
  EXPECT_EQ(misfitOf("ErrorCode", errorCodeJson(kNoIkSolution, "none")), "");
  EXPECT_EQ(misfitOf("Warning", warningJson("JOINT_LIMIT", "joint2 outside its limits", std::nullopt, 2)), "");
  EXPECT_EQ(misfitOf("Warning", warningJson("NEAR_WRIST_SINGULARITY", "|sin phi5| = 0.01", 0.01)), "");
  EXPECT_EQ(misfitOf("Singularity", treeOf([&](auto& w) { writeSingularity(w, SingularityDistance<double>{0.1, 0.2, 0.3}); })), "");
  const IkAnswer a = solveIk(arm, forward(arm.arm, q), q, {});
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(misfitOf("IkSlot", treeOf([&](auto& w) { writeSolution(w, arm, a.solutions.slot[std::size_t(i)], i, q); })), "");
  // A slot with a non-finite joint is written as unreachable, and still fits.
  Slot<double> broken = a.solutions.slot[0];
  broken.q[3] = std::nan("");
  EXPECT_EQ(misfitOf("IkSlot", treeOf([&](auto& w) { writeSolution(w, arm, broken, 0, q); })), "");
  EXPECT_EQ(misfitOf("IkReply", ikReplyJson(arm, a)), "");
  // At a wrist singularity (q5 = 0) the /fk reply carries warnings.
  const Json fk = fkReplyJson(arm, {0, 1.2, 1.5, 0, 0, 0});
  EXPECT_FALSE(fk["warnings"].empty());
  EXPECT_EQ(misfitOf("FkReply", fk), "");
  EXPECT_EQ(misfitOf("Robot", robotJson(arm)), "");
  // The check itself: a wrong count, an undocumented key, a wrong enum word are misfits.
  EXPECT_NE(misfitOf("JointState", Json{{"position", {0, 1, 2}}}), "");
  EXPECT_NE(misfitOf("Warning", Json{{"code", "X"}, {"message", "m"}, {"extra", 1}}), "");
  Json slot = treeOf([&](auto& w) { writeSolution(w, arm, a.solutions.slot[0], 0, q); });
  slot["branch"]["elbow"] = "sideways";
  EXPECT_NE(misfitOf("IkSlot", slot), "");
}

}  // namespace
