#include "commands.hpp"

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "batch_command.hpp"
#include "reachability_command.hpp"
#include "ik6r/arm_description.hpp"
#include "ik6r/batch.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/paper_protocol.hpp"
#include "ik6r/slot_names.hpp"
#include "ik6r/urdf/urdf_arm.hpp"
#include "ik6r/wire/pose_convert.hpp"

namespace ik6r::cli {
namespace {

using nlohmann::json;

// A usage or input error: reported as one stderr line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Minimal flag reader: flags with a fixed count of values, plus positionals.
class Args {
 public:
  Args(int argc, char** argv) : args_(argv + 1, argv + argc) {}

  bool flag(const std::string& name) {
    for (std::size_t i = 0; i < args_.size(); ++i)
      if (args_[i] == name) {
        args_.erase(args_.begin() + static_cast<std::ptrdiff_t>(i));
        return true;
      }
    return false;
  }
  std::optional<std::vector<std::string>> values(const std::string& name, std::size_t count) {
    for (std::size_t i = 0; i < args_.size(); ++i) {
      if (args_[i] != name) continue;
      if (i + count >= args_.size()) throw UsageError(name + " needs " + std::to_string(count) + " value(s)");
      std::vector<std::string> v(args_.begin() + static_cast<std::ptrdiff_t>(i + 1),
                                 args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      args_.erase(args_.begin() + static_cast<std::ptrdiff_t>(i), args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      return v;
    }
    return std::nullopt;
  }
  std::optional<std::string> value(const std::string& name) {
    auto v = values(name, 1);
    if (!v) return std::nullopt;
    return (*v)[0];
  }
  // Whatever is left must be positionals (no unknown flags).
  std::vector<std::string> positionals() const {
    for (const auto& a : args_)
      if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))
        throw UsageError("unknown option '" + a + "'");
    return args_;
  }

 private:
  std::vector<std::string> args_;
};

double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw UsageError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) throw UsageError(what + ": '" + text + "' is not finite");
  return v;
}

std::vector<double> parseNumbers(const std::vector<std::string>& v, const std::string& what) {
  std::vector<double> r;
  for (std::size_t i = 0; i < v.size(); ++i) r.push_back(parseNumber(v[i], what + "[" + std::to_string(i) + "]"));
  return r;
}

Variant parseVariant(const std::string& s) {
  for (Variant v : paper::kVariants)
    if (s == to_string(v)) return v;
  throw UsageError("--variant: unknown variant '" + s + "' (implicit-1..3, explicit-1..3)");
}

// --arm A (a preset, an arm JSON or a .urdf; --base and --tip pick the URDF's chain), or
// --from-urdf F, the same as --arm for a file that is a URDF whatever its name.
ArmDescription loadArm(Args& args) {
  urdf::ChainEnds ends;
  ends.base = args.value("--base").value_or("");
  ends.tip = args.value("--tip").value_or("");
  const std::optional<std::string> from_urdf = args.value("--from-urdf");
  const std::optional<std::string> arm = args.value("--arm");
  if (from_urdf && arm) throw UsageError("--from-urdf: give either --arm or --from-urdf");
  try {
    if (from_urdf) return urdf::loadUrdfFile(*from_urdf, ends);
    if ((!ends.base.empty() || !ends.tip.empty()) && !(arm && arm->size() > 5 && arm->substr(arm->size() - 5) == ".urdf"))
      throw UsageError("--base/--tip: only for an arm given as a URDF");
    return urdf::loadArm(arm.value_or("paper"), ends);
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(std::string(from_urdf ? "--from-urdf: " : "--arm: ") + e.what());
  }
}

Options<double> loadOptions(Args& args) {
  Options<double> o;
  if (auto v = args.value("--variant")) o.variant = parseVariant(*v);
  if (args.flag("--no-limits")) o.check_limits = false;
  return o;
}

std::vector<std::string> flagNames(std::uint16_t f) {
  std::vector<std::string> r;
  for (const SlotFlagName& n : kSlotFlagNames)
    if (f & n.flag) r.emplace_back(n.name);
  return r;
}

json poseJson(const Pose<double>& p) {
  const server::Quaternion q = server::toQuaternion(p.R);
  const server::Rpy r = server::toRpy(p.R);
  return {{"position", {{"x", p.p.x}, {"y", p.p.y}, {"z", p.p.z}}},
          {"orientation", {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}},
          {"rpy", {{"roll", r.roll}, {"pitch", r.pitch}, {"yaw", r.yaw}}}};
}

json jointsJson(const ArmDescription& d, const Joints<double>& q) {
  return {{"name", d.joint_names}, {"position", q}};
}

Joints<double> sixJoints(const std::vector<double>& v, const std::string& what, bool degrees) {
  if (v.size() != 6) throw UsageError(what + ": expected 6 joint values, got " + std::to_string(v.size()));
  Joints<double> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = degrees ? v[i] * kPi<double> / 180.0 : v[i];
  return q;
}

Pose<double> parsePose(Args& args) {
  Pose<double> pose;
  auto pos = args.values("--position", 3);
  if (!pos) throw UsageError("--position X Y Z is required");
  const auto p = parseNumbers(*pos, "--position");
  pose.p = {p[0], p[1], p[2]};
  auto quat = args.values("--quaternion", 4);
  auto rpy = args.values("--rpy", 3);
  auto mat = args.values("--matrix", 9);
  const int forms = (quat ? 1 : 0) + (rpy ? 1 : 0) + (mat ? 1 : 0);
  if (forms != 1) throw UsageError("give exactly one of --quaternion X Y Z W, --rpy R P Y, --matrix R11 .. R33");
  if (quat) {
    const auto v = parseNumbers(*quat, "--quaternion");
    const server::Quaternion q{v[0], v[1], v[2], v[3]};
    const std::string err = server::checkQuaternion(q);
    if (!err.empty()) throw UsageError("--quaternion: " + err);
    pose.R = server::toRotation(q);
  } else if (rpy) {
    const auto v = parseNumbers(*rpy, "--rpy");
    pose.R = server::toRotation(server::Rpy{v[0], v[1], v[2]});
  } else {
    const auto v = parseNumbers(*mat, "--matrix");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pose.R.m[i][j] = v[static_cast<std::size_t>(3 * i + j)];
    const std::string err = server::checkRotation(pose.R);
    if (!err.empty()) throw UsageError("--matrix: " + err);
  }
  return pose;
}

void printPoseTable(const Pose<double>& p) {
  const server::Quaternion q = server::toQuaternion(p.R);
  const server::Rpy r = server::toRpy(p.R);
  std::printf("position    x %.9f  y %.9f  z %.9f  (m)\n", p.p.x, p.p.y, p.p.z);
  std::printf("quaternion  x %.9f  y %.9f  z %.9f  w %.9f\n", q.x, q.y, q.z, q.w);
  std::printf("rpy         roll %.9f  pitch %.9f  yaw %.9f  (rad)\n", r.roll, r.pitch, r.yaw);
  std::printf("matrix      [%.9f %.9f %.9f; %.9f %.9f %.9f; %.9f %.9f %.9f]\n", p.R.m[0][0], p.R.m[0][1], p.R.m[0][2],
              p.R.m[1][0], p.R.m[1][1], p.R.m[1][2], p.R.m[2][0], p.R.m[2][1], p.R.m[2][2]);
}

template <class F>
int guarded(const char* command, F&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "ik6r %s: %s\n", command, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ik6r %s: %s\n", command, e.what());
    return kExitFailure;
  }
}

}  // namespace

int runFk(int argc, char** argv) {
  return guarded("fk", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    const bool as_json = args.flag("--json");
    const bool degrees = args.flag("--deg");
    const Joints<double> q = sixJoints(parseNumbers(args.positionals(), "joint"), "joints", degrees);
    const Pose<double> p = forward(d.arm, q);
    const Vec3<double> w = wristPoint(d.arm, p);
    const server::Manipulability m = server::manipulability(d.arm, q);
    bool outside = false;
    for (int i = 0; i < 6; ++i)
      if (!d.arm.continuous[static_cast<std::size_t>(i)] &&
          (q[static_cast<std::size_t>(i)] < d.arm.lower[static_cast<std::size_t>(i)] ||
           q[static_cast<std::size_t>(i)] > d.arm.upper[static_cast<std::size_t>(i)]))
        outside = true;
    if (as_json) {
      json j = {{"arm", d.name}, {"joint_state", jointsJson(d, q)}, {"pose", poseJson(p)},
                {"wrist_point", {{"x", w.x}, {"y", w.y}, {"z", w.z}}},
                {"manipulability", m.yoshikawa}, {"condition", std::isfinite(m.condition) ? json(m.condition) : json(nullptr)},
                {"within_limits", !outside}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("arm         %s\n", d.name.c_str());
      printPoseTable(p);
      std::printf("wrist point x %.9f  y %.9f  z %.9f  (m)\n", w.x, w.y, w.z);
      std::printf("manipulability %.6g  condition %.6g%s\n", m.yoshikawa, m.condition,
                  outside ? "  (joints outside the arm's limits)" : "");
    }
    return kExitOk;
  });
}

int runIk(int argc, char** argv) {
  return guarded("ik", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    const bool as_json = args.flag("--json");
    const bool degrees = args.flag("--deg");
    Options<double> opt = loadOptions(args);
    Joints<double> seed{};
    if (auto s = args.values("--seed", 6)) seed = sixJoints(parseNumbers(*s, "--seed"), "--seed", degrees);
    const Pose<double> pose = parsePose(args);
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    const Solutions<double> all = inverse(d.arm, pose, seed, opt);
    if (all.status == Status::invalid_pose || all.status == Status::invalid_seed)
      throw UsageError(std::string("solver refused the input: ") + to_string(all.status));
    const Nearest<double> best = nearestOf(all, seed);
    if (as_json) {
      json slots = json::array();
      for (int i = 0; i < 8; ++i) {
        const Slot<double>& s = all.slot[static_cast<std::size_t>(i)];
        json reasons = json::array();
        for (int k = 0; k < 6; ++k)
          if (s.limit_mask & (1u << k)) reasons.push_back("JOINT_LIMIT:j" + std::to_string(k + 1));
        if (s.status == Status::approximate || s.status == Status::unreachable) reasons.push_back("UNREACHABLE");
        slots.push_back({{"index", i},
                         {"branch", {{"shoulder", branchName(i, BranchPart::shoulder)}, {"elbow", branchName(i, BranchPart::elbow)}, {"wrist", branchName(i, BranchPart::wrist)}}},
                         {"valid", s.valid()},
                         {"status", to_string(s.status)},
                         {"reasons", reasons},
                         {"flags", flagNames(s.flags)},
                         {"joint_state", jointsJson(d, s.q)},
                         {"distance_from_seed", jointDistance(s.q, seed)},
                         {"singularity", {{"shoulder", s.distance.shoulder}, {"elbow", s.distance.elbow}, {"wrist", s.distance.wrist}}}});
      }
      json j = {{"arm", d.name}, {"status", to_string(all.status)}, {"best_index", best.status == Status::ok ? best.index : -1},
                {"solutions", slots}, {"workspace", {{"reachable", all.workspace_margin >= 0}, {"margin", all.workspace_margin}}}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("slot shoulder elbow wrist  status       %12s %12s %12s %12s %12s %12s  flags\n", "q1", "q2", "q3", "q4",
                  "q5", "q6");
      for (int i = 0; i < 8; ++i) {
        const Slot<double>& s = all.slot[static_cast<std::size_t>(i)];
        std::string flags;
        for (const auto& f : flagNames(s.flags)) flags += (flags.empty() ? "" : ",") + f;
        for (int k = 0; k < 6; ++k)
          if (s.limit_mask & (1u << k)) flags += (flags.empty() ? "limit:j" : ",limit:j") + std::to_string(k + 1);
        std::printf("%-4d %-8s %-5s %-6s %-12s %12.9f %12.9f %12.9f %12.9f %12.9f %12.9f  %s\n", i, branchName(i, BranchPart::shoulder),
                    branchName(i, BranchPart::elbow), branchName(i, BranchPart::wrist), to_string(s.status), s.q[0], s.q[1], s.q[2], s.q[3], s.q[4], s.q[5],
                    flags.c_str());
      }
      if (best.index >= 0)
        std::printf("nearest: slot %d (%s), joint motion %.9f rad from the seed\n", best.index, to_string(best.status),
                    jointDistance(best.solution.q, seed));
      std::printf("workspace margin %.6f m%s\n", all.workspace_margin, all.workspace_margin < 0 ? " (outside)" : "");
    }
    return all.status == Status::ok ? kExitOk : kExitNoSolution;
  });
}

int runBatch(int argc, char** argv) {
  return guarded("batch", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    const Options<double> opt = loadOptions(args);
    BatchArgs b;
    const auto input = args.value("--input");
    if (!input) throw UsageError("--input FILE is required ('-' for CSV on stdin)");
    b.input = *input;
    b.output = args.value("--output");
    b.seeds = args.value("--seeds");
    b.status = args.value("--status");
    b.all = args.flag("--all");
    if (auto v = args.value("--threads")) {
      const double x = parseNumber(*v, "--threads");
      if (x < 0 || x > 1024 || x != std::floor(x)) throw UsageError("--threads: must be an integer 0..1024 (0: every core)");
      b.threads = static_cast<unsigned>(x);
    }
    if (auto v = args.value("--chunk")) {
      const double x = parseNumber(*v, "--chunk");
      if (x < 1 || x > 1e7 || x != std::floor(x)) throw UsageError("--chunk: must be an integer 1..1e7");
      b.chunk = static_cast<std::size_t>(x);
    }
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    try {
      return runBatchWith(d, opt, b);  // batch_command.cpp
    } catch (const BatchInputError& e) {
      throw UsageError(e.what());
    }
  });
}

namespace {

constexpr std::size_t kPaperChunk = 1024;

template <class S>
void paperRun(const ArmDescription& d, std::size_t n, std::uint64_t seed, const char* scalar, bool strict) {
  const BasicArm<S> arm = d.arm.template cast<S>();
  std::vector<Joints<S>> joints(n);
  std::vector<Pose<S>> poses(n);
  paper::Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    for (std::size_t k = 0; k < 6; ++k) joints[i][k] = static_cast<S>(q[k]);
    poses[i] = forward(arm, joints[i]);
  }
  std::vector<S> max_errors(n);
  char buf[2048];
  for (Variant v : paper::kVariants) {
    const Options<S> opt = paper::protocolOptions<S>(v, !strict);
    paper::Summary<S> s;
    s.max_errors = max_errors.data();
    s.capacity = n;
    for (std::size_t i = 0; i < n; ++i) s.add(paper::evaluate(arm, joints[i], opt));
    // Time IK + selection alone, as the paper's Table 4 does: all 8 slots through the batch API
    // (the single call's bits, ik6r/batch.hpp), in chunks, on one core, then eq. 49's pick.
    volatile S sink = S(0);
    std::vector<Solutions<S>> all(kPaperChunk);
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; i += kPaperChunk) {
      const std::size_t m = n - i < kPaperChunk ? n - i : kPaperChunk;
      inverseBatch(arm, poses.data() + i, joints.data() + i, m, all.data(), opt);
      for (std::size_t k = 0; k < m; ++k) sink = sink + nearestOf(all[k], joints[i + k]).solution.q[0];
    }
    const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(n);
    double pct[8];
    paper::percentiles(max_errors.data(), n, pct);
    paper::formatVariant(buf, sizeof buf, scalar, v, pct, s.meanError(), static_cast<double>(s.worst_position),
                         static_cast<double>(s.worst_rotation), s.count, s.unsolved, s.non_finite, ns, "ns");
    std::fputs(buf, stdout);
  }
}

// The floor under a tail: the same S poses solved in the wider type W (x87 long double for
// double, double for float), nearest to the same joints. What this still misses, no solver in S
// can recover: it is the conditioning of the pose after its rounding, not the solver's.
template <class S, class W>
void paperFloor(const ArmDescription& d, std::size_t n, std::uint64_t seed, const char* scalar, const char* wide,
                bool strict) {
  const BasicArm<S> arm = d.arm.template cast<S>();
  const BasicArm<W> wide_arm = d.arm.template cast<W>();
  Options<W> opt = paper::protocolOptions<W>(Variant::explicit_2, !strict);
  // The poses are only as exact as S: a stretched or folded arm may land outside by S's rounding.
  opt.reach_tolerance = static_cast<W>(paper::protocolOptions<S>(Variant::explicit_2, !strict).reach_tolerance);
  std::vector<double> max_errors(n);
  double sum = 0;
  paper::Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const Joints<double> q = paper::randomJoints(rng);
    Joints<S> qs{};
    Joints<W> qw{};
    for (std::size_t k = 0; k < 6; ++k) {
      qs[k] = static_cast<S>(q[k]);
      qw[k] = static_cast<W>(qs[k]);
    }
    const Pose<W> pose = forward(arm, qs).template cast<W>();
    const Nearest<W> best = nearestOf(inverse(wide_arm, pose, qw, opt), qw);
    double worst = 0;
    for (std::size_t k = 0; k < 6; ++k) {
      const double e = static_cast<double>(std::fabs(wrapToPi(best.solution.q[k] - qw[k])));
      sum += e;
      worst = std::max(worst, e);
    }
    max_errors[i] = worst;
  }
  double pct[8];
  paper::percentiles(max_errors.data(), n, pct);
  std::printf("FLOOR scalar=%s solved_in=%s variant=explicit-2 samples=%zu mean=%.3e p50=%.3e p99=%.3e p100=%.3e"
              "  (the %s poses solved in %s: the part of the error that is the pose's rounding)\n",
              scalar, wide, n, sum / (6.0 * static_cast<double>(n)), pct[3], pct[6], pct[7], scalar, wide);
}

}  // namespace

int runPaperTable(int argc, char** argv) {
  return guarded("paper-table", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    std::size_t n = 100000;
    std::uint64_t seed = 1;
    if (auto v = args.value("--samples")) {
      const double x = parseNumber(*v, "--samples");
      if (x < 1 || x > 1e8 || x != std::floor(x)) throw UsageError("--samples: must be an integer 1..1e8");
      n = static_cast<std::size_t>(x);
    }
    if (auto v = args.value("--seed")) {
      const double x = parseNumber(*v, "--seed");
      if (x < 0 || x != std::floor(x) || x > 9e15) throw UsageError("--seed: must be a non-negative integer");
      seed = static_cast<std::uint64_t>(x);
    }
    const bool only_double = args.flag("--double-only");
    const bool strict = args.flag("--strict-paper");
    const bool floor = args.flag("--floor");
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    char buf[512];
    paper::formatHeader(buf, sizeof buf, n, seed);
    std::fputs(buf, stdout);
    paperRun<double>(d, n, seed, "double", strict);
    if (floor) paperFloor<double, long double>(d, n, seed, "double", "long-double", strict);
    if (!only_double) {
      paperRun<float>(d, n, seed, "float", strict);
      if (floor) paperFloor<float, double>(d, n, seed, "float", "double", strict);
    }
    return kExitOk;
  });
}

int runReachability(int argc, char** argv) {
  return guarded("reachability", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    ReachabilityArgs r;
    const auto output = args.value("--output");
    if (!output) throw UsageError("--output FILE.npy is required");
    r.output = *output;
    if (auto v = args.value("--voxel")) {
      r.voxel = parseNumber(*v, "--voxel");
      if (!(r.voxel >= 0.005 && r.voxel <= 1.0)) throw UsageError("--voxel: must be 0.005 .. 1 m");
    }
    if (auto v = args.value("--orientations")) {
      const double x = parseNumber(*v, "--orientations");
      if (x < 1 || x > 100000 || x != std::floor(x)) throw UsageError("--orientations: must be an integer 1..100000");
      r.orientations = static_cast<int>(x);
    }
    if (auto v = args.value("--threads")) {
      const double x = parseNumber(*v, "--threads");
      if (x < 0 || x > 1024 || x != std::floor(x)) throw UsageError("--threads: must be an integer 0..1024 (0: every core)");
      r.threads = static_cast<unsigned>(x);
    }
    r.check_limits = !args.flag("--no-limits");
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    return runReachabilityWith(d, r);  // reachability_command.cpp
  });
}

int runArm(int argc, char** argv) {
  return guarded("arm", [&] {
    Args args(argc, argv);
    const ArmDescription d = loadArm(args);
    const bool as_urdf = args.flag("--to-urdf");
    if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
    if (as_urdf)
      std::cout << urdf::exportUrdf(d);
    else
      std::cout << toJson(d) << "\n";
    return kExitOk;
  });
}

}  // namespace ik6r::cli
