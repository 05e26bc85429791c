#include "remote.hpp"

#include <httplib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"

namespace {

using Json = nlohmann::json;
using ik6r::cli::kExitFailure;
using ik6r::cli::kExitNoSolution;
using ik6r::cli::kExitOk;
using ik6r::cli::kExitUsage;

constexpr const char* kUsage =
    "usage: ik6r remote <call> --url http://HOST:PORT [--token T] [--client NAME] [--timeout S]\n"
    "calls:\n"
    "  ik --position X Y Z (--quaternion X Y Z W | --rpy R P Y | --matrix R11 .. R33)\n"
    "     [--seed q1 .. q6] [--variant V]     POST /api/v1/ik (exit 3 without an exact solution)\n"
    "  fk q1 .. q6                            POST /api/v1/fk\n"
    "  state                                  GET  /api/v1/state\n"
    "  move (--joints q1 .. q6 | --position X Y Z (--quaternion ..|--rpy ..|--matrix ..))\n"
    "       [--arm]                           take control (and arm), then POST /api/v1/move\n"
    "  estop [--reset]                        POST /api/v1/estop (or take control, then /estop/reset)\n"
    "  release                                POST /api/v1/control/release (needs the lease)\n"
    "Control is a lease: the call that takes it prints the lease on stderr; later calls that act\n"
    "as the holder (move, estop --reset, release) give it with --lease L or IK6R_LEASE.\n"
    "Units are SI (m, rad). The reply is printed as JSON on stdout.\n";

int usage(const std::string& message) {
  std::fprintf(stderr, "ik6r remote: %s\n%s", message.c_str(), kUsage);
  return kExitUsage;
}

bool parseNumber(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(out);
}

struct Args {
  std::string call, url, token, client, variant, lease;
  double timeout_s = 10;
  std::vector<double> position, quaternion, rpy, matrix, seed, joints, positional;
  bool arm = false, reset = false;
};

// Reads `n` numbers after argv[i] into out; false with a message on failure.
bool numbers(int argc, char** argv, int& i, std::size_t n, std::vector<double>& out, std::string& error) {
  const std::string flag = argv[i];
  out.clear();
  for (std::size_t k = 0; k < n; ++k) {
    if (i + 1 >= argc) {
      error = flag + " needs " + std::to_string(n) + " numbers";
      return false;
    }
    double v;
    if (!parseNumber(argv[++i], v)) {
      error = flag + ": '" + argv[i] + "' is not a finite number";
      return false;
    }
    out.push_back(v);
  }
  return true;
}

bool parseArgs(int argc, char** argv, Args& a, std::string& error) {
  if (argc < 2) {
    error = "missing call";
    return false;
  }
  a.call = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    auto text = [&](std::string& out) {
      if (i + 1 >= argc) {
        error = f + " needs a value";
        return false;
      }
      out = argv[++i];
      return true;
    };
    bool ok = true;
    if (f == "--url") ok = text(a.url);
    else if (f == "--token") ok = text(a.token);
    else if (f == "--client") ok = text(a.client);
    else if (f == "--lease") ok = text(a.lease);
    else if (f == "--variant") ok = text(a.variant);
    else if (f == "--timeout") {
      std::string t;
      ok = text(t) && parseNumber(t.c_str(), a.timeout_s) && a.timeout_s > 0 && a.timeout_s <= 3600;
      if (!ok && error.empty()) error = "--timeout needs seconds (0..3600]";
    } else if (f == "--position") ok = numbers(argc, argv, i, 3, a.position, error);
    else if (f == "--quaternion") ok = numbers(argc, argv, i, 4, a.quaternion, error);
    else if (f == "--rpy") ok = numbers(argc, argv, i, 3, a.rpy, error);
    else if (f == "--matrix") ok = numbers(argc, argv, i, 9, a.matrix, error);
    else if (f == "--seed") ok = numbers(argc, argv, i, 6, a.seed, error);
    else if (f == "--joints") ok = numbers(argc, argv, i, 6, a.joints, error);
    else if (f == "--arm") a.arm = true;
    else if (f == "--reset") a.reset = true;
    else if (!f.empty() && (f[0] != '-' || (f.size() > 1 && (std::isdigit(static_cast<unsigned char>(f[1])) || f[1] == '.')))) {
      double v;
      if (!parseNumber(f.c_str(), v)) {
        error = "'" + f + "' is not a finite number";
        return false;
      }
      a.positional.push_back(v);
    } else {
      error = "unknown option " + f;
      return false;
    }
    if (!ok) return false;
  }
  if (a.url.empty()) {
    error = "--url is required (e.g. --url http://127.0.0.1:8080)";
    return false;
  }
  if (a.url.rfind("http://", 0) != 0) {
    error = "--url must start with http:// (this client speaks plain HTTP)";
    return false;
  }
  while (!a.url.empty() && a.url.back() == '/') a.url.pop_back();
  return true;
}

// The pose from --position and exactly one orientation form, as the wire's Pose JSON.
bool poseJson(const Args& a, Json& pose, std::string& error) {
  if (a.position.empty()) {
    error = "--position X Y Z is required";
    return false;
  }
  const int forms = int(!a.quaternion.empty()) + int(!a.rpy.empty()) + int(!a.matrix.empty());
  if (forms != 1) {
    error = "give exactly one of --quaternion, --rpy, --matrix";
    return false;
  }
  pose = {{"position", {{"x", a.position[0]}, {"y", a.position[1]}, {"z", a.position[2]}}}};
  if (!a.quaternion.empty())
    pose["orientation"] = {{"x", a.quaternion[0]}, {"y", a.quaternion[1]}, {"z", a.quaternion[2]}, {"w", a.quaternion[3]}};
  else if (!a.rpy.empty())
    pose["rpy"] = {{"roll", a.rpy[0]}, {"pitch", a.rpy[1]}, {"yaw", a.rpy[2]}};
  else
    pose["matrix"] = {{a.matrix[0], a.matrix[1], a.matrix[2]}, {a.matrix[3], a.matrix[4], a.matrix[5]},
                      {a.matrix[6], a.matrix[7], a.matrix[8]}};
  return true;
}

class Remote {
 public:
  explicit Remote(const Args& a) : client_(a.url) {
    const auto seconds = static_cast<time_t>(a.timeout_s);
    const auto micros = static_cast<time_t>((a.timeout_s - static_cast<double>(seconds)) * 1e6);
    client_.set_connection_timeout(seconds, micros);
    client_.set_read_timeout(seconds, micros);
    client_.set_write_timeout(seconds, micros);
    if (!a.token.empty()) headers_.emplace("Authorization", "Bearer " + a.token);
    if (!a.client.empty()) headers_.emplace("X-Ik6r-Client", a.client);
    setLease(a.lease);
  }
  void setLease(const std::string& lease) {
    headers_.erase("X-Ik6r-Lease");
    if (!lease.empty()) headers_.emplace("X-Ik6r-Lease", lease);
  }

  // HTTP status (0 if no reply) and the parsed body (null if it was not JSON).
  int call(const char* method, const std::string& path, const Json* body, Json& reply) {
    httplib::Result res = std::string(method) == "GET"
                              ? client_.Get(path.c_str(), headers_)
                              : client_.Post(path.c_str(), headers_, body ? body->dump() : std::string(),
                                             body ? "application/json" : "text/plain");
    if (!res) {
      std::fprintf(stderr, "ik6r remote: %s %s: %s\n", method, path.c_str(), httplib::to_string(res.error()).c_str());
      return 0;
    }
    reply = Json::parse(res->body, nullptr, false);
    if (reply.is_discarded()) reply = nullptr;
    return res->status;
  }

 private:
  httplib::Client client_;
  httplib::Headers headers_;
};

int report(int status, const Json& reply, int ok_status = 200) {
  if (status == 0) return kExitFailure;
  std::printf("%s\n", reply.is_null() ? "null" : reply.dump(2).c_str());
  if (status != ok_status) {
    std::fprintf(stderr, "ik6r remote: HTTP %d\n", status);
    return status == 400 ? kExitUsage : kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int runRemote(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  Args a;
  std::string error;
  if (!parseArgs(argc, argv, a, error)) return usage(error);
  if (a.lease.empty())
    if (const char* env = std::getenv("IK6R_LEASE"); env != nullptr) a.lease = env;
  Remote remote(a);
  Json reply;
  // Takes control (or confirms it under the lease given) and keeps the lease for the calls
  // that follow; a new lease is printed, so the next command can act as the same holder.
  auto takeControl = [&]() {
    const int status = remote.call("POST", "/api/v1/control/request", nullptr, reply);
    if (status != 200) return status;
    const std::string lease = reply.value("lease", std::string());
    if (!lease.empty() && lease != a.lease)
      std::fprintf(stderr, "ik6r remote: control lease %s (give --lease %s or IK6R_LEASE to later calls)\n",
                   lease.c_str(), lease.c_str());
    remote.setLease(lease);
    return status;
  };

  if (a.call == "ik") {
    Json body;
    if (!poseJson(a, body["pose"], error)) return usage(error);
    if (!a.seed.empty()) body["seed"] = {{"position", a.seed}};
    if (!a.variant.empty()) body["options"] = {{"variant", a.variant}};
    const int status = remote.call("POST", "/api/v1/ik", &body, reply);
    const int rc = report(status, reply);
    if (rc == kExitOk && reply.value("/error_code/name"_json_pointer, std::string()) != "SUCCESS") return kExitNoSolution;
    return rc;
  }
  if (a.call == "fk") {
    std::vector<double> q = a.joints.empty() ? a.positional : a.joints;
    if (q.size() != 6) return usage("fk needs 6 joint values (rad)");
    const Json body = {{"joint_state", {{"position", q}}}};
    return report(remote.call("POST", "/api/v1/fk", &body, reply), reply);
  }
  if (a.call == "state") return report(remote.call("GET", "/api/v1/state", nullptr, reply), reply);
  if (a.call == "estop") {
    if (!a.reset) return report(remote.call("POST", "/api/v1/estop", nullptr, reply), reply);
    if (const int status = takeControl(); status != 200) return report(status, reply);
    return report(remote.call("POST", "/api/v1/estop/reset", nullptr, reply), reply);
  }
  if (a.call == "release") return report(remote.call("POST", "/api/v1/control/release", nullptr, reply), reply);
  if (a.call == "move") {
    Json body;
    if (!a.joints.empty()) {
      if (!a.position.empty()) return usage("give --joints or a pose, not both");
      body["joint_state"] = {{"position", a.joints}};
    } else {
      if (!poseJson(a, body["pose"], error)) return usage(error);
      if (!a.seed.empty()) body["seed"] = {{"position", a.seed}};
    }
    int status = takeControl();
    if (status != 200) return report(status, reply);
    if (a.arm) {
      status = remote.call("POST", "/api/v1/arm", nullptr, reply);
      if (status != 200) return report(status, reply);
    }
    return report(remote.call("POST", "/api/v1/move", &body, reply), reply, 202);
  }
  return usage("unknown call '" + a.call + "' (ik, fk, state, move, estop, release)");
}
