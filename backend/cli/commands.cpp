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
#include <utility>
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

Result<Joints<double>> sixJoints(const std::vector<double>& v, const std::string& what, bool degrees) {
  if (v.size() != 6) return usageError(what + ": expected 6 joint values, got " + std::to_string(v.size()));
  Joints<double> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = degrees ? v[i] * kPi<double> / 180.0 : v[i];
  return q;
}

// The numbers after `flag` (`count` of them); none when `flag` is not given.
Result<std::optional<std::vector<double>>> flagNumbers(Args& args, const std::string& flag, std::size_t count) {
  const auto text = args.values(flag, count);
  if (!text) return text.failure();
  if (!*text) return std::optional<std::vector<double>>();
  auto v = parseNumbers(**text, flag);
  if (!v) return v.failure();
  return std::optional<std::vector<double>>(std::move(*v));
}

Result<Pose<double>> parsePose(Args& args) {
  server::PoseForms forms;
  const auto pos = flagNumbers(args, "--position", 3);
  if (!pos) return pos.failure();
  if (!*pos) return usageError("--position X Y Z is required");
  const std::vector<double>& p = **pos;
  forms.position = {p[0], p[1], p[2]};
  const auto quat = flagNumbers(args, "--quaternion", 4);
  if (!quat) return quat.failure();
  if (*quat) {
    const std::vector<double>& v = **quat;
    forms.quaternion = server::Quaternion{v[0], v[1], v[2], v[3]};
  }
  const auto rpy = flagNumbers(args, "--rpy", 3);
  if (!rpy) return rpy.failure();
  if (*rpy) {
    const std::vector<double>& v = **rpy;
    forms.rpy = server::Rpy{v[0], v[1], v[2]};
  }
  const auto mat = flagNumbers(args, "--matrix", 9);
  if (!mat) return mat.failure();
  if (*mat) {
    const std::vector<double>& v = **mat;
    Mat3<double> R{};
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) R.m[i][j] = v[3 * i + j];
    forms.matrix = R;
  }
  server::PoseResult r = server::poseFromForms(forms, server::kCliPoseFormNames);
  if (r.ok()) return r.pose;
  switch (r.input) {
    case server::PoseInput::pose: return usageError(r.message);
    case server::PoseInput::position: return usageError("--position: " + r.message);
    case server::PoseInput::quaternion: return usageError("--quaternion: " + r.message);
    case server::PoseInput::rpy: return usageError("--rpy: " + r.message);
    case server::PoseInput::matrix: return usageError("--matrix: " + r.message);
  }
  return usageError(r.message);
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

Result<int> runFk(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  const bool as_json = args.flag("--json");
  const bool degrees = args.flag("--deg");
  const auto positionals = args.positionals();
  if (!positionals) return positionals.failure();
  const auto numbers = parseNumbers(*positionals, "joint");
  if (!numbers) return numbers.failure();
  const Result<Joints<double>> joints = sixJoints(*numbers, "joints", degrees);
  if (!joints) return joints.failure();
  const Joints<double>& q = *joints;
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
}

Result<int> runIk(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  const bool as_json = args.flag("--json");
  const bool degrees = args.flag("--deg");
  const Result<Options<double>> opt = loadOptions(args);
  if (!opt) return opt.failure();
  Joints<double> seed{};
  const auto seed_numbers = flagNumbers(args, "--seed", 6);
  if (!seed_numbers) return seed_numbers.failure();
  if (*seed_numbers) {
    const Result<Joints<double>> s = sixJoints(**seed_numbers, "--seed", degrees);
    if (!s) return s.failure();
    seed = *s;
  }
  const Result<Pose<double>> pose = parsePose(args);
  if (!pose) return pose.failure();
  if (const Result<> rest = args.noneLeft(); !rest) return rest.failure();
  const Solutions<double> all = inverse(d.arm, *pose, seed, *opt);
  if (all.status == Status::invalid_pose || all.status == Status::invalid_seed)
    return usageError(std::string("solver refused the input: ") + to_string(all.status));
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
}

Result<int> runBatch(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  const Result<Options<double>> opt = loadOptions(args);
  if (!opt) return opt.failure();
  BatchArgs b;
  const auto input = args.value("--input");
  if (!input) return input.failure();
  if (!*input) return usageError("--input FILE is required ('-' for CSV on stdin)");
  b.input = **input;
  for (auto [flag, into] : {std::pair{"--output", &b.output}, std::pair{"--seeds", &b.seeds}, std::pair{"--status", &b.status}}) {
    auto v = args.value(flag);
    if (!v) return v.failure();
    *into = std::move(*v);
  }
  b.all = args.flag("--all");
  const auto threads = threadCount(args);
  if (!threads) return threads.failure();
  if (*threads) b.threads = **threads;
  const auto chunk = integerValue(args, "--chunk", 1, 1e7, "must be an integer 1..1e7");
  if (!chunk) return chunk.failure();
  if (*chunk) b.chunk = static_cast<std::size_t>(**chunk);
  if (const Result<> rest = args.noneLeft(); !rest) return rest.failure();
  return runBatchWith(d, *opt, b);  // batch_command.cpp
}

Result<int> runReachability(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  ReachabilityArgs r;
  const auto output = args.value("--output");
  if (!output) return output.failure();
  if (!*output) return usageError("--output FILE.npy is required");
  r.output = **output;
  const auto voxel = args.value("--voxel");
  if (!voxel) return voxel.failure();
  if (*voxel) {
    const Result<double> x = parseNumber(**voxel, "--voxel");
    if (!x) return x.failure();
    r.voxel = *x;
    if (!(r.voxel >= 0.005 && r.voxel <= 1.0)) return usageError("--voxel: must be 0.005 .. 1 m");
  }
  const auto orientations = integerValue(args, "--orientations", 1, 100000, "must be an integer 1..100000");
  if (!orientations) return orientations.failure();
  if (*orientations) r.orientations = static_cast<int>(**orientations);
  const auto threads = threadCount(args);
  if (!threads) return threads.failure();
  if (*threads) r.threads = **threads;
  r.check_limits = !args.flag("--no-limits");
  if (const Result<> rest = args.noneLeft(); !rest) return rest.failure();
  return runReachabilityWith(d, r);  // reachability_command.cpp
}

Result<int> runArm(int argc, char** argv) {
  Args args(argc, argv);
  const Result<ArmDescription> arm = loadArm(args);
  if (!arm) return arm.failure();
  const ArmDescription& d = *arm;
  const bool as_urdf = args.flag("--to-urdf");
  if (const Result<> rest = args.noneLeft(); !rest) return rest.failure();
  if (as_urdf)
    std::cout << urdf::exportUrdf(d);
  else
    std::cout << toJson(d) << "\n";
  return kExitOk;
}

}  // namespace ik6r::cli
