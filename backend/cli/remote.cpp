#include "remote.hpp"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "result.hpp"

namespace {

using Json = nlohmann::json;
using ik6r::cli::Done;
using ik6r::cli::Failure;
using ik6r::cli::kExitFailure;
using ik6r::cli::kExitNoSolution;
using ik6r::cli::kExitOk;
using ik6r::cli::kExitUsage;
using ik6r::cli::Result;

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

// A usage error: its line, then the usage text (main prints the message and a newline).
Failure usage(const std::string& message) {
  std::string text = message + "\n" + kUsage;
  text.pop_back();
  return ik6r::cli::usageError(text);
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

// Reads the `n` numbers after argv[i] (the flag), leaving i at the last.
Result<std::vector<double>> numbers(int argc, char** argv, int& i, std::size_t n) {
  const std::string flag = argv[i];
  std::vector<double> out;
  for (std::size_t k = 0; k < n; ++k) {
    if (i + 1 >= argc) return usage(flag + " needs " + std::to_string(n) + " numbers");
    double v;
    if (!parseNumber(argv[++i], v)) return usage(flag + ": '" + argv[i] + "' is not a finite number");
    out.push_back(v);
  }
  return out;
}

Result<Args> parseArgs(int argc, char** argv) {
  if (argc < 2) return usage("missing call");
  Args a;
  a.call = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string f = argv[i];
    // The value after the flag, into `out`.
    auto text = [&](std::string& out) -> Result<> {
      if (i + 1 >= argc) return usage(f + " needs a value");
      out = argv[++i];
      return Done{};
    };
    // The numbers after the flag, into `out`.
    auto numbersInto = [&](std::size_t n, std::vector<double>& out) -> Result<> {
      Result<std::vector<double>> v = numbers(argc, argv, i, n);
      if (!v) return v.failure();
      out = std::move(*v);
      return Done{};
    };
    Result<> read = Done{};
    if (f == "--url") read = text(a.url);
    else if (f == "--token") read = text(a.token);
    else if (f == "--client") read = text(a.client);
    else if (f == "--lease") read = text(a.lease);
    else if (f == "--variant") read = text(a.variant);
    else if (f == "--timeout") {
      std::string t;
      read = text(t);
      if (read && !(parseNumber(t.c_str(), a.timeout_s) && a.timeout_s > 0 && a.timeout_s <= 3600))
        read = usage("--timeout needs seconds (0..3600]");
    } else if (f == "--position") read = numbersInto(3, a.position);
    else if (f == "--quaternion") read = numbersInto(4, a.quaternion);
    else if (f == "--rpy") read = numbersInto(3, a.rpy);
    else if (f == "--matrix") read = numbersInto(9, a.matrix);
    else if (f == "--seed") read = numbersInto(6, a.seed);
    else if (f == "--joints") read = numbersInto(6, a.joints);
    else if (f == "--arm") a.arm = true;
    else if (f == "--reset") a.reset = true;
    else if (!f.empty() && (f[0] != '-' || (f.size() > 1 && (std::isdigit(static_cast<unsigned char>(f[1])) || f[1] == '.')))) {
      double v;
      if (!parseNumber(f.c_str(), v)) return usage("'" + f + "' is not a finite number");
      a.positional.push_back(v);
    } else {
      return usage("unknown option " + f);
    }
    if (!read) return read.failure();
  }
  if (a.url.empty()) return usage("--url is required (e.g. --url http://127.0.0.1:8080)");
  if (a.url.rfind("http://", 0) != 0) return usage("--url must start with http:// (this client speaks plain HTTP)");
  while (!a.url.empty() && a.url.back() == '/') a.url.pop_back();
  // http://HOST[:PORT] and nothing after it: httplib reads the port with stoi, which throws
  // on one out of int's range, and a path here would be sent as part of the host.
  const std::string authority = a.url.size() > 7 ? a.url.substr(7) : std::string();
  if (authority.empty() || authority.find('/') != std::string::npos) return usage("--url must be http://HOST:PORT (no path)");
  const std::size_t colon = authority.rfind(':');
  if (colon != std::string::npos && authority.find(']', colon) == std::string::npos) {
    const std::string port = authority.substr(colon + 1);
    const bool digits = !port.empty() && port.size() <= 5 && std::all_of(port.begin(), port.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
    if (!digits || std::stoi(port) < 1 || std::stoi(port) > 65535) return usage("--url port '" + port + "' is not a number from 1 to 65535");
  }
  return a;
}

// The pose from --position and exactly one orientation form, as the wire's Pose JSON.
Result<Json> poseJson(const Args& a) {
  if (a.position.empty()) return usage("--position X Y Z is required");
  const int forms = int(!a.quaternion.empty()) + int(!a.rpy.empty()) + int(!a.matrix.empty());
  if (forms != 1) return usage("give exactly one of --quaternion, --rpy, --matrix");
  Json pose = {{"position", {{"x", a.position[0]}, {"y", a.position[1]}, {"z", a.position[2]}}}};
  if (!a.quaternion.empty())
    pose["orientation"] = {{"x", a.quaternion[0]}, {"y", a.quaternion[1]}, {"z", a.quaternion[2]}, {"w", a.quaternion[3]}};
  else if (!a.rpy.empty())
    pose["rpy"] = {{"roll", a.rpy[0]}, {"pitch", a.rpy[1]}, {"yaw", a.rpy[2]}};
  else
    pose["matrix"] = {{a.matrix[0], a.matrix[1], a.matrix[2]}, {a.matrix[3], a.matrix[4], a.matrix[5]},
                      {a.matrix[6], a.matrix[7], a.matrix[8]}};
  return pose;
}

// A server's answer: its HTTP status and the parsed body (null if it was not JSON).
struct Reply {
  int status = 0;
  Json body;
};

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

  // The reply, or the Failure (exit code 1) of a server that did not answer.
  Result<Reply> call(const char* method, const std::string& path, const Json* body) {
    httplib::Result res = std::string(method) == "GET"
                              ? client_.Get(path.c_str(), headers_)
                              : client_.Post(path.c_str(), headers_, body ? body->dump() : std::string(),
                                             body ? "application/json" : "text/plain");
    if (!res) return ik6r::cli::runFailure(std::string(method) + " " + path + ": " + httplib::to_string(res.error()));
    Reply reply{res->status, Json::parse(res->body, nullptr, false)};
    if (reply.body.is_discarded()) reply.body = nullptr;
    return reply;
  }

 private:
  httplib::Client client_;
  httplib::Headers headers_;
};

// The reply on stdout; the call's exit code, or the Failure of a status other than `ok_status`
// (exit code 2 for a 400, else 1).
Result<int> report(const Result<Reply>& reply, int ok_status = 200) {
  if (!reply) return reply.failure();
  std::printf("%s\n", reply->body.is_null() ? "null" : reply->body.dump(2).c_str());
  if (reply->status != ok_status)
    return Failure{reply->status == 400 ? kExitUsage : kExitFailure, "HTTP " + std::to_string(reply->status)};
  return kExitOk;
}

}  // namespace

Result<int> ik6r::cli::runRemote(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  Result<Args> parsed = parseArgs(argc, argv);
  if (!parsed) return parsed.failure();
  Args& a = *parsed;
  if (a.lease.empty())
    if (const char* env = std::getenv("IK6R_LEASE"); env != nullptr) a.lease = env;
  Remote remote(a);
  // Takes control (or confirms it under the lease given) and keeps the lease for the calls
  // that follow; a new lease is printed, so the next command can act as the same holder.
  auto takeControl = [&]() {
    Result<Reply> reply = remote.call("POST", "/api/v1/control/request", nullptr);
    if (!reply || reply->status != 200) return reply;
    const std::string lease = reply->body.value("lease", std::string());
    if (!lease.empty() && lease != a.lease)
      std::fprintf(stderr, "ik6r remote: control lease %s (give --lease %s or IK6R_LEASE to later calls)\n",
                   lease.c_str(), lease.c_str());
    remote.setLease(lease);
    return reply;
  };
  auto succeeded = [](const Result<Reply>& reply) { return reply && reply->status == 200; };

  if (a.call == "ik") {
    Result<Json> pose = poseJson(a);
    if (!pose) return pose.failure();
    Json body = {{"pose", std::move(*pose)}};
    if (!a.seed.empty()) body["seed"] = {{"position", a.seed}};
    if (!a.variant.empty()) body["options"] = {{"variant", a.variant}};
    const Result<Reply> reply = remote.call("POST", "/api/v1/ik", &body);
    const Result<int> rc = report(reply);
    if (rc && reply->body.value("/error_code/name"_json_pointer, std::string()) != "SUCCESS")
      return kExitNoSolution;
    return rc;
  }
  if (a.call == "fk") {
    std::vector<double> q = a.joints.empty() ? a.positional : a.joints;
    if (q.size() != 6) return usage("fk needs 6 joint values (rad)");
    const Json body = {{"joint_state", {{"position", q}}}};
    return report(remote.call("POST", "/api/v1/fk", &body));
  }
  if (a.call == "state") return report(remote.call("GET", "/api/v1/state", nullptr));
  if (a.call == "estop") {
    if (!a.reset) return report(remote.call("POST", "/api/v1/estop", nullptr));
    if (const Result<Reply> control = takeControl(); !succeeded(control)) return report(control);
    return report(remote.call("POST", "/api/v1/estop/reset", nullptr));
  }
  if (a.call == "release") return report(remote.call("POST", "/api/v1/control/release", nullptr));
  if (a.call == "move") {
    Json body;
    if (!a.joints.empty()) {
      if (!a.position.empty()) return usage("give --joints or a pose, not both");
      body["joint_state"] = {{"position", a.joints}};
    } else {
      Result<Json> pose = poseJson(a);
      if (!pose) return pose.failure();
      body["pose"] = std::move(*pose);
      if (!a.seed.empty()) body["seed"] = {{"position", a.seed}};
    }
    if (const Result<Reply> control = takeControl(); !succeeded(control)) return report(control);
    if (a.arm)
      if (const Result<Reply> armed = remote.call("POST", "/api/v1/arm", nullptr); !succeeded(armed)) return report(armed);
    return report(remote.call("POST", "/api/v1/move", &body), 202);
  }
  return usage("unknown call '" + a.call + "' (ik, fk, state, move, estop, release)");
}
