// The floor under any pruned `nearest`: ONE branch (front shoulder, elbow up, no flip) with
// the host path's own arithmetic for lane 0 (solver/src/inverse_lanes.cpp; the goal and the
// wrap are the solver's own functions), its 7 atan2s in one batch, and nothing else: no
// selection, no flags, no limits, no workspace cases, no turn for joint 6. Not a solver (it answers inside the workspace only); it measures how
// short a single branch can be, beside the real rows of the same run. The second row takes
// the atan2 batch out as well: what the dependent chain of square roots and divisions costs.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "bench_data.hpp"
#include "../../solver/src/atan2_batch.hpp"
#include "../../solver/src/inverse_common.hpp"

namespace {

using namespace ik6r;

template <bool with_atan2>
__attribute__((noinline)) Joints<double> oneBranch(const Arm& arm, const Pose<double>& pose) noexcept {
  Joints<double> q{};
  detail::Goal<double> g;
  if (!detail::prepareGoal(arm, pose, g)) return q;
  const Vec3<double>& m = g.m;
  const Vec3<double>& n = g.n;
  const Vec3<double>& o = g.o;
  const Vec3<double>& p05 = g.p05;
  const double shoulder = g.shoulder_distance;
  const double c1 = p05.x / shoulder, s1 = p05.y / shoulder;
  const double a2 = arm.a2, x1 = shoulder - arm.a1, z1 = p05.z - arm.d1;
  const double l25_sq = x1 * x1 + z1 * z1, l25 = std::sqrt(l25_sq);
  const double l35_sq = arm.d4 * arm.d4 + arm.a3 * arm.a3, l35 = std::sqrt(l35_sq);
  const double k2n = std::fmax((l35 - a2 + l25) * (l35 + a2 - l25), 0.0);
  const double k2d = std::fmax((a2 + l25 - l35) * (a2 + l25 + l35), 0.0);
  const double root = std::sqrt(k2n * k2d);
  const double cos_part = (a2 * a2 - l35_sq) + l25_sq, inv = 1.0 / (2 * a2 * l25_sq);
  const double c2 = -(cos_part * x1 - root * z1) * inv, s2 = (root * x1 + cos_part * z1) * inv;
  const double fx = x1 + a2 * c2, fz = z1 - a2 * s2;
  const double cc = arm.d4 * fx + arm.a3 * fz, ss = arm.a3 * fx - arm.d4 * fz;
  const double inv35 = 1.0 / l35_sq, c23 = cc * inv35, s23 = ss * inv35;
  const double um = m.x * c1 + m.y * s1, un = n.x * c1 + n.y * s1, uo = o.x * c1 + o.y * s1;
  const double m6x = um * c23 - m.z * s23, m6y = m.y * c1 - m.x * s1, m6z = um * s23 + m.z * c23;
  const double n6x = un * c23 - n.z * s23, o6x = uo * c23 - o.z * s23;
  const double sin5 = std::sqrt(m6y * m6y + m6z * m6z);
  alignas(32) double y[8] = {z1, root, p05.y, s23, -m6y, -n6x, sin5, 0};
  alignas(32) double x[8] = {x1, k2d, p05.x, c23, m6z, -o6x, m6x, 1};
  if (with_atan2) detail::atan2Batch(y, x, y, 8);
  else
    for (int k = 0; k < 8; ++k) y[k] += x[k];
  const double pi = kPi<double>, phi2 = pi - 2 * y[1] - y[0];
  const double phi[6] = {y[2], phi2, phi2 - y[3], y[4], y[6], y[5]};
  for (int j = 0; j < 6; ++j) q[static_cast<std::size_t>(j)] = detail::wrapFast(arm.toJoint(j, phi[j]));
  return q;
}

template <bool with_atan2>
void BM_OneBranch(benchmark::State& state) {
  const bench::DataSet<double>& d = bench::dataSet<double>();
  std::size_t i = 0;
  for (auto _ : state) {
    const Joints<double> q = oneBranch<with_atan2>(d.arm, d.poses[i]);
    benchmark::DoNotOptimize(q);
    i = (i + 1) % bench::kPoses;
  }
}

BENCHMARK(BM_OneBranch<true>)->Name("floor_one_branch/double");
BENCHMARK(BM_OneBranch<false>)->Name("floor_one_branch_no_atan2/double");

}  // namespace

namespace ik6r::bench {

void reportBranchFloor(const std::map<std::string, double>& ns) {
  // That the floor computes the branch it claims: joints 1-5 of slot 0 (joint 6 is continuous
  // and the solver puts it on the current turn) wherever that slot is exact.
  const DataSet<double>& d = dataSet<double>();
  Options<double> opt;
  opt.check_limits = false;
  int exact = 0, same = 0;
  for (std::size_t i = 0; i < kPoses; ++i) {
    const Solutions<double> solutions = inverse(d.arm, d.poses[i], d.joints[i], opt);
    const Slot<double>& slot = solutions.slot[0];
    if (slot.status != Status::ok) continue;
    ++exact;
    const Joints<double> q = oneBranch<true>(d.arm, d.poses[i]);
    bool all = true;
    for (std::size_t j = 0; j < 5; ++j) all = all && q[j] == slot.q[j];
    same += all ? 1 : 0;
  }
  std::printf("\nfloor_one_branch reproduces slot 0 bit for bit (joints 1-5) on %d of %d exact poses\n", same, exact);
  const char* rows[] = {"floor_one_branch/double", "floor_one_branch_no_atan2/double"};
  for (const char* r : rows)
    if (ns.count(r) && ns.count("nearest/double"))
      std::printf("  %-32s = %6.1f ns, %4.2f of nearest/double\n", r, ns.at(r), ns.at(r) / ns.at("nearest/double"));
}

}  // namespace ik6r::bench
