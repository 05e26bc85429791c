#include "ik6r/wire/openapi.hpp"

#include "ik6r/slot_names.hpp"

namespace ik6r::server {
namespace {

Json ref(const char* name) { return {{"$ref", std::string("#/components/schemas/") + name}}; }

Json jsonContent(Json schema, Json example = nullptr) {
  Json media = {{"schema", std::move(schema)}};
  if (!example.is_null()) media["example"] = std::move(example);
  return {{"application/json", std::move(media)}};
}

Json branchEnum(BranchPart part) { return {{"enum", {branchWord(part, 0), branchWord(part, 1)}}}; }

Json reply(const char* description, const char* schema) {
  return {{"description", description}, {"content", jsonContent(ref(schema))}};
}

Json number() { return {{"type", "number"}}; }
Json numbers(int n) { return {{"type", "array"}, {"items", number()}, {"minItems", n}, {"maxItems", n}}; }
Json xyz(std::initializer_list<const char*> keys) {
  Json props = Json::object();
  Json req = Json::array();
  for (const char* k : keys) {
    props[k] = number();
    req.push_back(k);
  }
  return {{"type", "object"}, {"properties", props}, {"required", req}};
}

Json operation(const char* summary, Json responses, Json request_schema = nullptr, Json example = nullptr) {
  Json op = {{"summary", summary}, {"responses", std::move(responses)}};
  if (!request_schema.is_null())
    op["requestBody"] = {{"required", true}, {"content", jsonContent(std::move(request_schema), std::move(example))}};
  return op;
}

}  // namespace

Json openApiDocument(const ArmDescription& arm, const std::string& version) {
  const Json pose_example = {{"position", {{"x", 0.6}, {"y", 0.1}, {"z", 0.4}}},
                             {"orientation", {{"x", 0}, {"y", 0.7071068}, {"z", 0}, {"w", 0.7071068}}}};
  const Json joints_example = {{"name", arm.joint_names}, {"position", {0, 1.2, 1.5, 0, 0.4, 0}}};
  const Json ik_example = {{"pose", pose_example}, {"seed", joints_example}, {"options", {{"variant", "explicit-2"}}}};
  const Json fk_example = {{"joint_state", joints_example}};

  const Json bad = reply("malformed input, an unknown key included; the message names the field", "Error");
  const Json forbidden = reply("foreign Origin or missing token", "Error");
  const Json unauthorized = reply("token required", "Error");
  const Json conflict = reply("the caller does not hold control, or the arm is not armed", "Refusal");
  const Json locked = reply("e-stop latched", "Refusal");

  Json schemas;
  schemas["Pose"] = {{"type", "object"},
                     {"description", "geometry_msgs/Pose; on input rpy or matrix may replace orientation (exactly one)"},
                     {"properties",
                      {{"position", xyz({"x", "y", "z"})},
                       {"orientation", xyz({"x", "y", "z", "w"})},
                       {"rpy", xyz({"roll", "pitch", "yaw"})},
                       {"matrix", {{"type", "array"}, {"items", numbers(3)}, {"minItems", 3}, {"maxItems", 3}}}}},
                     {"required", {"position"}}};
  schemas["JointState"] = {{"type", "object"},
                           {"properties",
                            {{"name", {{"type", "array"}, {"items", {{"type", "string"}}}, {"minItems", 6}, {"maxItems", 6}}},
                             {"position", numbers(6)}}},
                           {"required", {"position"}}};
  schemas["ErrorCode"] = {{"type", "object"},
                          {"properties", {{"val", {{"type", "integer"}}}, {"name", {{"type", "string"}}}, {"message", {{"type", "string"}}}}},
                          {"required", {"val", "name", "message"}}};
  schemas["Error"] = {{"type", "object"},
                      {"properties",
                       {{"error", {{"type", "object"},
                                   {"properties", {{"field", {{"type", "string"}}}, {"message", {{"type", "string"}}}}},
                                   {"required", {"field", "message"}}}}}},
                      {"required", {"error"}}};
  schemas["Refusal"] = {{"type", "object"}, {"properties", {{"error_code", ref("ErrorCode")}}}, {"required", {"error_code"}}};
  schemas["Warning"] = {{"type", "object"},
                        {"properties",
                         {{"code", {{"type", "string"}}},
                          {"value", {{"type", "number"}, {"nullable", true}}},
                          {"joint", {{"type", "integer"}, {"nullable", true}}},
                          {"message", {{"type", "string"}}}}}};
  schemas["Singularity"] = xyz({"shoulder", "elbow", "wrist"});
  schemas["IkSlot"] = {
      {"type", "object"},
      {"properties",
       {{"index", {{"type", "integer"}, {"minimum", 0}, {"maximum", 7}}},
        {"branch", {{"type", "object"}, {"properties", {{"shoulder", branchEnum(BranchPart::shoulder)}, {"elbow", branchEnum(BranchPart::elbow)}, {"wrist", branchEnum(BranchPart::wrist)}}}}},
        {"valid", {{"type", "boolean"}}},
        {"status", {{"enum", {"ok", "approximate", "joint_limit", "unreachable", "singular", "invalid_pose", "invalid_seed"}}}},
        {"reasons", {{"type", "array"}, {"items", {{"type", "string"}}}}},
        {"flags", {{"type", "array"}, {"items", {{"type", "string"}}}}},
        {"joint_state", ref("JointState")},
        {"distance_from_seed", number()},
        {"singularity", ref("Singularity")}}}};
  schemas["IkReply"] = {{"type", "object"},
                        {"properties",
                         {{"error_code", ref("ErrorCode")},
                          {"best_index", {{"type", "integer"}, {"minimum", -1}, {"maximum", 7}}},
                          {"solutions", {{"type", "array"}, {"items", ref("IkSlot")}, {"minItems", 8}, {"maxItems", 8}}},
                          {"warnings", {{"type", "array"}, {"items", ref("Warning")}}},
                          {"workspace", {{"type", "object"}, {"properties", {{"reachable", {{"type", "boolean"}}}, {"margin", number()}}}}},
                          {"approximate_pose", ref("Pose")}}},
                        {"required", {"error_code", "best_index", "solutions", "warnings", "workspace"}}};
  schemas["FkReply"] = {{"type", "object"},
                        {"properties",
                         {{"error_code", ref("ErrorCode")},
                          {"pose", ref("Pose")},
                          {"rpy", xyz({"roll", "pitch", "yaw"})},
                          {"frames", {{"type", "array"}, {"items", ref("Pose")}, {"minItems", 7}, {"maxItems", 7}}},
                          {"singularity", ref("Singularity")},
                          {"manipulability", number()},
                          {"warnings", {{"type", "array"}, {"items", ref("Warning")}}}}},
                        {"required", {"error_code", "pose", "frames", "singularity", "manipulability"}}};
  schemas["Info"] = {{"type", "object"},
                     {"required", {"name", "version", "robot", "joint_names", "limits", "units", "capabilities", "serial"}}};
  schemas["Robot"] = {{"type", "object"},
                      {"required", {"name", "joint_names", "geometry", "chain", "limits", "motors", "home", "workspace"}}};
  const Json boolean = {{"type", "boolean"}}, integer = {{"type", "integer"}}, text = {{"type", "string"}};
  const Json nullable_text = {{"type", "string"}, {"nullable", true}};
  const Json warnings = {{"type", "array"}, {"items", ref("Warning")}};
  auto object = [](Json properties) {
    Json required = Json::array();
    for (const auto& [k, v] : properties.items()) required.push_back(k);
    return Json{{"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
  };
  schemas["State"] = {{"type", "object"},
                      {"properties",
                       {{"seq", integer},
                        {"stamp", number()},
                        {"mode", {{"enum", {"disarmed", "armed", "holding", "estop"}}}},
                        {"reasons", {{"type", "array"}, {"items", text}}},
                        {"estop", boolean},
                        {"armed", boolean},
                        {"live", boolean},
                        {"controller", nullable_text},
                        {"controller_name", nullable_text},
                        {"handover", {{"type", "object"},
                                      {"nullable", true},
                                      {"properties", {{"from", text}, {"name", nullable_text}, {"expires_in_s", number()}}}}},
                        {"you_control", boolean},
                        {"observers", integer},
                        {"commanded", ref("JointState")},
                        {"measured", ref("JointState")},
                        {"tcp_pose", ref("Pose")},
                        {"target_pose", {{"nullable", true}, {"allOf", {ref("Pose")}}}},
                        {"link", object({{"state", {{"enum", {"connected", "lost", "reconnecting", "connecting", "none"}}}},
                                         {"quality", number()},
                                         {"age_s", number()},
                                         {"message", text},
                                         {"cycle_rate_hz", number()},
                                         {"overruns", integer},
                                         {"saturated", boolean}})},
                        {"motors", {{"type", "array"},
                                    {"items", object({{"id", integer}, {"error", integer}, {"alert", boolean},
                                                      {"fault", text}, {"torque", boolean}})},
                                    {"minItems", 6},
                                    {"maxItems", 6}}},
                        {"warnings", warnings},
                        {"measured_warnings", warnings},
                        {"deadman", object({{"engaged", boolean}, {"held", boolean}})},
                        {"speed_scale", numbers(6)},
                        {"counters", object({{"refused_jumps", integer}, {"stale_holds", integer}, {"move_timeouts", integer},
                                             {"dropped_state_frames", integer}, {"internal_errors", integer},
                                             {"driver_cycles", integer}})}}},
                      {"required", {"seq", "stamp", "mode", "reasons", "estop", "armed", "controller", "commanded", "measured", "tcp_pose", "link", "motors"}}};
  schemas["Control"] = {{"type", "object"},
                        {"properties", {{"owner", {{"type", "string"}, {"nullable", true}}},
                                        {"you", {{"type", "boolean"}}},
                                        {"lease", {{"type", "string"}, {"description", "when granted: send as X-Ik6r-Lease"}}},
                                        {"error_code", ref("ErrorCode")}}},
                        {"required", {"owner", "you"}}};
  schemas["MoveRequest"] = {{"type", "object"},
                            {"description", "exactly one of joint_state, pose (+ seed, options)"},
                            {"properties", {{"joint_state", ref("JointState")}, {"pose", ref("Pose")}, {"seed", ref("JointState")}}}};
  schemas["MoveReply"] = {{"type", "object"},
                          {"properties", {{"accepted", {{"type", "boolean"}}}, {"target", ref("JointState")}}},
                          {"required", {"accepted", "target"}}};
  schemas["Estop"] = {{"type", "object"}, {"properties", {{"estop", {{"type", "boolean"}}}}}, {"required", {"estop"}}};
  schemas["Armed"] = {{"type", "object"}, {"properties", {{"armed", {{"type", "boolean"}}}}}, {"required", {"armed"}}};
  const Json ik_request = {{"type", "object"},
                           {"properties",
                            {{"pose", ref("Pose")},
                             {"seed", ref("JointState")},
                             {"options", {{"type", "object"},
                                          {"properties", {{"variant", {{"enum", {"implicit-1", "implicit-2", "implicit-3", "explicit-1", "explicit-2", "explicit-3"}}}},
                                                          {"check_limits", {{"type", "boolean"}}}}}}}}},
                           {"required", {"pose"}}};
  const Json fk_request = {{"type", "object"}, {"properties", {{"joint_state", ref("JointState")}}}, {"required", {"joint_state"}}};

  const Json ik_op = operation("All 8 IK slots in branch order, the best index and warnings",
                               {{"200", reply("solved (kinematic failures are answers: see error_code)", "IkReply")},
                                {"400", bad}, {"401", unauthorized}, {"403", forbidden}},
                               ik_request, ik_example);
  const Json fk_op = operation("Pose, frames, singularity distances and manipulability for joints",
                               {{"200", reply("pose", "FkReply")}, {"400", bad}, {"401", unauthorized}, {"403", forbidden}},
                               fk_request, fk_example);
  const Json secured = {{"401", unauthorized}, {"403", forbidden}};
  auto with = [&](Json responses) {
    for (auto& [k, v] : secured.items()) responses[k] = v;
    return responses;
  };

  Json paths;
  paths["/api/v1/info"]["get"] = operation("Version, robot, joint names, limits, units, capabilities",
                                           with({{"200", reply("info", "Info")}}));
  paths["/api/v1/robot"]["get"] = operation("The arm description the page draws from", with({{"200", reply("robot", "Robot")}}));
  paths["/api/v1/reachability"]["get"] = operation(
      "The arm's reachability map, computed on the first request off the control path: 202 {state: computing, done, total} "
      "until ready, then {state: ready, voxel, orientations, grid, columns, points: [[x, y, z, fraction, manipulability]]} "
      "for the reachable voxels",
      with({{"200", {{"description", "the map"}}}, {"202", {{"description", "still computing"}}},
            {"404", {{"description", "this server computes no reachability map"}}}}));
  paths["/api/v1/robot.urdf"]["get"] = operation(
      "The arm as a URDF (links base_link, link_1..link_6, tool0; ik6r arm --from-urdf reads it back to the same arm)",
      with({{"200", {{"description", "URDF"}, {"content", {{"application/xml", {{"schema", {{"type", "string"}}}}}}}}}}));
  paths["/api/v1/state"]["get"] = operation("Commanded and measured joints, TCP pose, supervisor mode, link status",
                                            with({{"200", reply("state", "State")}}));
  paths["/api/v1/openapi.json"]["get"] = operation("This document", {{"200", {{"description", "OpenAPI 3.0 document"}}}});
  paths["/api/v1/ik"]["post"] = ik_op;
  paths["/ik"]["post"] = ik_op;
  paths["/api/v1/fk"]["post"] = fk_op;
  paths["/fk"]["post"] = fk_op;
  paths["/api/v1/move"]["post"] = operation(
      "Joint or pose target for the arm (needs control, its X-Ik6r-Lease and an armed supervisor; at most 0.5 rad "
      "per joint from the commanded joints, followed for at most 3 s)",
      with({{"202", reply("accepted: the supervisor moves there within its speed limits", "MoveReply")},
            {"400", bad}, {"409", conflict}, {"422", reply("unreachable, outside the limits, or refused", "Refusal")},
            {"423", locked}}),
      ref("MoveRequest"), fk_example);
  paths["/api/v1/estop"]["post"] = operation("Latch the e-stop (anyone)", with({{"200", reply("latched", "Estop")}}));
  paths["/api/v1/estop/reset"]["post"] = operation("Release the e-stop latch (needs control and its lease; stays disarmed)",
                                                   with({{"200", reply("released", "Estop")}, {"409", conflict}}));
  paths["/api/v1/arm"]["post"] = operation("Arm (needs control and its lease, no e-stop, link connected)",
                                           with({{"200", reply("armed", "Armed")}, {"409", conflict}, {"423", locked}}));
  paths["/api/v1/reboot"]["post"] = operation(
      "Reboot the motors that report a hardware error (needs control and its lease, disarmed; torque stays off, "
      "goal := present)",
      with({{"200", {{"description", "rebooted"}}}, {"409", conflict}}));
  paths["/api/v1/disarm"]["post"] = operation("Disarm and hold (anyone)", with({{"200", reply("disarmed", "Armed")}}));
  paths["/api/v1/control/request"]["post"] = operation("Take control (granted when nobody else holds it); the reply's lease goes in X-Ik6r-Lease",
                                                       with({{"200", reply("granted", "Control")}, {"409", reply("another client holds control", "Control")}}));
  paths["/api/v1/control/release"]["post"] = operation("Give control back (disarms; needs the lease)", with({{"200", reply("released", "Control")}}));

  return {{"openapi", "3.0.3"},
          {"info",
           {{"title", "ik6r-teleop"},
            {"version", version},
            {"description", "REST API of ik6r-server (docs/protocol.md). SI units; poses are geometry_msgs/Pose, "
                            "joints sensor_msgs/JointState. The X-Ik6r-Client header names the caller for control "
                            "ownership; control/request hands out a lease that the holder's later calls carry as "
                            "X-Ik6r-Lease. When the server requires a token, send Authorization: Bearer TOKEN."}}},
          {"servers", {{{"url", "/"}}}},
          {"components",
           {{"schemas", std::move(schemas)},
            {"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}}}},
          {"security", {Json::object(), {{"bearer", Json::array()}}}},
          {"paths", std::move(paths)}};
}

}  // namespace ik6r::server
