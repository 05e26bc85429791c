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

#include "args.hpp"
#include "batch_command.hpp"
#include "reachability_command.hpp"
#include "ik6r/arm_description.hpp"
#include "ik6r/batch.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/slot_names.hpp"
#include "ik6r/urdf/urdf_arm.hpp"
#include "ik6r/wire/api.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "ik6r/wire/pose_forms.hpp"
#include "ik6r/wire/shape_writers.hpp"

namespace ik6r::cli {
namespace {

using nlohmann::json;

std::vector<std::string> flagNames(std::uint16_t f) {
  std::vector<std::string> r;
  for (const SlotFlagName& n : kSlotFlagNames)
    if (f & n.flag) r.emplace_back(n.name);
  return r;
}

// The wire's Pose with the rotation also as roll-pitch-yaw, for a reader of the CLI's output.
json poseWithRpyJson(const Pose<double>& p) {
  json j = server::poseJson(p);
  j["rpy"] = server::rpyJson(p);
  return j;
}

Joints<double> sixJoints(const std::vector<double>& v, const std::string& what, bool degrees) {
  if (v.size() != 6) throw UsageError(what + ": expected 6 joint values, got " + std::to_string(v.size()));
  Joints<double> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = degrees ? v[i] * kPi<double> / 180.0 : v[i];
  return q;
}

Pose<double> parsePose(Args& args) {
  server::PoseForms forms;
  auto pos = args.values("--position", 3);
  if (!pos) throw UsageError("--position X Y Z is required");
  const auto p = parseNumbers(*pos, "--position");
  forms.position = {p[0], p[1], p[2]};
  if (auto quat = args.values("--quaternion", 4)) {
    const auto v = parseNumbers(*quat, "--quaternion");
    forms.quaternion = server::Quaternion{v[0], v[1], v[2], v[3]};
  }
  if (auto rpy = args.values("--rpy", 3)) {
    const auto v = parseNumbers(*rpy, "--rpy");
    forms.rpy = server::Rpy{v[0], v[1], v[2]};
  }
  if (auto mat = args.values("--matrix", 9)) {
    const auto v = parseNumbers(*mat, "--matrix");
    Mat3<double> R{};
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) R.m[i][j] = v[3 * i + j];
    forms.matrix = R;
  }
  server::PoseResult r = server::poseFromForms(forms, server::kCliPoseFormNames);
  if (r.ok()) return r.pose;
  switch (r.input) {
    case server::PoseInput::pose: throw UsageError(r.message);
    case server::PoseInput::position: throw UsageError("--position: " + r.message);
    case server::PoseInput::quaternion: throw UsageError("--quaternion: " + r.message);
    case server::PoseInput::rpy: throw UsageError("--rpy: " + r.message);
    case server::PoseInput::matrix: throw UsageError("--matrix: " + r.message);
  }
  throw UsageError(r.message);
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
      json j = {{"arm", d.name}, {"joint_state", server::jointStateJson(d, q)}, {"pose", poseWithRpyJson(p)},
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
      const json slots = server::treeOf([&](auto& w) {
        w.beginArray();
        for (int i = 0; i < 8; ++i) server::writeSolution(w, d, all.slot[static_cast<std::size_t>(i)], i, seed);
        w.endArray();
      });
      json j = {{"arm", d.name}, {"status", to_string(all.status)}, {"best_index", best.status == Status::ok ? best.index : -1},
                {"solutions", slots}, {"workspace", server::treeOf([&](auto& w) { server::writeWorkspace(w, all.workspace_margin); })}};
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
