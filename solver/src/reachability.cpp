// The reachability map (ik6r/reachability.hpp). Voxels go to the pool in slabs (the caller
// reports progress between them); a worker takes a run of voxels, and for each builds the
// poses of every orientation, leaves out those whose wrist point no shoulder can reach (the
// elbow's triangle bounds: no exact solution is possible there, so nothing is lost), solves
// the rest in one batch and counts the exact ones.
#include "ik6r/reachability.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "ik6r/batch.hpp"
#include "ik6r/batch_pool.hpp"
#include "ik6r/forward.hpp"

namespace ik6r {

std::vector<Mat3<double>> uniformOrientations(int n) {
  std::vector<Mat3<double>> r;
  if (n <= 0) return r;
  r.reserve(static_cast<std::size_t>(n));
  const double phi = std::sqrt(2.0), psi = 1.533751168755204288118041;
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5, t = s / n;
    const double a = 2 * kPi<double> * s / phi, b = 2 * kPi<double> * s / psi;
    const double rr = std::sqrt(t), RR = std::sqrt(1 - t);
    const double x = rr * std::sin(a), y = rr * std::cos(a), z = RR * std::sin(b), w = RR * std::cos(b);
    r.push_back(Mat3<double>{{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                              {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                              {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}});
  }
  return r;
}

double manipulability(const Arm& arm, const Joints<double>& q) noexcept {
  double phi[6];
  for (int i = 0; i < 6; ++i) phi[i] = arm.toModel(i, q[static_cast<std::size_t>(i)]);
  const double c2 = std::cos(phi[1]), c23 = std::cos(phi[1] - phi[2]), s23 = std::sin(phi[1] - phi[2]);
  const double rho = arm.a1 - arm.a2 * c2 + arm.d4 * c23 + arm.a3 * s23;  // as forward(): the wrist point from axis 1
  // Twice the elbow triangle's area: |upper arm x forearm| in the arm's plane.
  const double area2 = arm.a2 * std::fabs(arm.a3 * std::cos(phi[2]) + arm.d4 * std::sin(phi[2]));
  return std::fabs(rho) * area2 * std::fabs(std::sin(phi[4]));
}

Vec3<double> ReachabilityMap::centre(std::size_t index) const noexcept {
  const std::size_t iz = index % static_cast<std::size_t>(nz), rest = index / static_cast<std::size_t>(nz);
  const std::size_t iy = rest % static_cast<std::size_t>(ny), ix = rest / static_cast<std::size_t>(ny);
  return {origin.x + voxel * static_cast<double>(ix), origin.y + voxel * static_cast<double>(iy),
          origin.z + voxel * static_cast<double>(iz)};
}

namespace {

struct Job {
  const Arm* arm;
  const Options<double>* options;
  const std::vector<Mat3<double>>* rotations;
  const std::vector<Vec3<double>>* offsets;  // wrist point - flange point, per orientation
  ReachabilityMap* map;
  std::size_t first;  // the slab's first voxel
  double l_lo, l_hi;  // |p25| for which an exact elbow exists (with the reach tolerance)
  std::atomic<std::size_t> solved{0};  // poses solved (added once a part)
};

void voxels(void* context, std::size_t begin, std::size_t end) noexcept {
  Job& job = *static_cast<Job*>(context);
  const Arm& arm = *job.arm;
  const std::vector<Mat3<double>>& rotations = *job.rotations;
  const std::vector<Vec3<double>>& offsets = *job.offsets;
  ReachabilityMap& map = *job.map;
  const std::size_t k = rotations.size();
  // Each thread's own buffers, kept between calls.
  thread_local std::vector<Pose<double>> poses;
  thread_local std::vector<double> heights;
  thread_local std::vector<Solutions<double>> all;
  poses.resize(k);
  heights.resize(k);
  all.resize(k);
  const double a2 = arm.a2, l35 = std::sqrt(arm.d4 * arm.d4 + arm.a3 * arm.a3);
  const double lo2 = job.l_lo > 0 ? job.l_lo * job.l_lo : 0.0, hi2 = job.l_hi * job.l_hi;
  std::size_t solved = 0;
  for (std::size_t v = job.first + begin; v < job.first + end; ++v) {
    const Vec3<double> c = map.centre(v);
    std::size_t n = 0;
    for (std::size_t r = 0; r < k; ++r) {
      // The wrist point is the voxel's centre plus the orientation's own offset.
      const Vec3<double> w = c + offsets[r];
      const double rho = std::sqrt(w.x * w.x + w.y * w.y), z1 = w.z - arm.d1;
      const double xf = rho - arm.a1, xb = -rho - arm.a1;
      const double lf = xf * xf + z1 * z1, lb = xb * xb + z1 * z1;
      if (!((lf >= lo2 && lf <= hi2) || (lb >= lo2 && lb <= hi2))) continue;
      poses[n].R = rotations[r];
      poses[n].p = c;
      heights[n] = z1;
      ++n;
    }
    inverseBatch(arm, poses.data(), static_cast<const Joints<double>*>(nullptr), n, all.data(), *job.options);
    solved += n;
    std::size_t exact = 0;
    double best = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (all[i].status != Status::ok) continue;
      ++exact;
      // |det J| = rho * 2 A * |sin phi5|, 2 A from the elbow triangle's sides by Heron in the
      // factored form of elbowAlgebra (k2n k2d = 16 A^2), one per shoulder.
      const double rho = all[i].slot[0].distance.shoulder, z1 = heights[i];
      double area2[2];
      for (int s = 0; s < 2; ++s) {
        const double x1 = (s == 0 ? rho : -rho) - arm.a1;
        const double l25 = std::sqrt(x1 * x1 + z1 * z1);
        const double k2n = std::max(0.0, (l35 - a2 + l25) * (l35 + a2 - l25));
        const double k2d = std::max(0.0, (a2 + l25 - l35) * (a2 + l25 + l35));
        area2[s] = 0.5 * std::sqrt(k2n * k2d);
      }
      for (std::size_t s = 0; s < 8; ++s) {
        const Slot<double>& slot = all[i].slot[s];
        if (slot.status == Status::ok)
          best = std::max(best, rho * area2[slotShoulder(static_cast<int>(s))] * slot.distance.wrist);
      }
    }
    map.fraction[v] = static_cast<float>(static_cast<double>(exact) / static_cast<double>(k));
    map.manipulability[v] = static_cast<float>(best);
  }
  job.solved.fetch_add(solved, std::memory_order_relaxed);
}

}  // namespace

ReachabilityMap reachabilityMap(const Arm& arm, const ReachabilityOptions& options, BatchPool& pool,
                                const std::function<void(std::size_t, std::size_t)>& progress) {
  ReachabilityMap map;
  map.voxel = options.voxel;
  map.orientations = options.orientations;
  const double tool = std::sqrt(dot(arm.tool.p, arm.tool.p));
  const double l35 = std::sqrt(arm.d4 * arm.d4 + arm.a3 * arm.a3);
  const double reach = arm.a2 + l35 + arm.d6 + tool;
  const double half_xy = std::fabs(arm.a1) + reach;
  const double v = options.voxel;
  map.nx = map.ny = static_cast<int>(std::ceil(2 * half_xy / v));
  map.nz = static_cast<int>(std::ceil(2 * reach / v));
  map.origin = {-(map.nx - 1) * v / 2, -(map.ny - 1) * v / 2, arm.d1 - (map.nz - 1) * v / 2};
  const std::size_t total = static_cast<std::size_t>(map.nx) * static_cast<std::size_t>(map.ny) * static_cast<std::size_t>(map.nz);
  map.fraction.assign(total, 0.0f);
  map.manipulability.assign(total, 0.0f);
  const std::vector<Mat3<double>> rotations = uniformOrientations(options.orientations);
  Options<double> opt;
  opt.check_limits = options.check_limits;
  Job job;
  job.arm = &arm;
  job.options = &opt;
  job.rotations = &rotations;
  // wristPoint(pose) = p + R (ti.p - d6 ti.R e1) with ti the tool's inverse: per orientation.
  const Pose<double> ti = inverse(arm.tool);
  const Vec3<double> local = ti.p - arm.d6 * ti.R.col(0);
  std::vector<Vec3<double>> offsets;
  offsets.reserve(rotations.size());
  for (const Mat3<double>& R : rotations) offsets.push_back(R * local);
  job.offsets = &offsets;
  job.map = &map;
  const double slack = opt.reach_tolerance + 1e-9;
  job.l_lo = std::fabs(arm.a2 - l35) - slack;
  job.l_hi = arm.a2 + l35 + slack;
  // Slabs of voxels, parts of 8 voxels (1,600 poses at 200 orientations) for the threads.
  const std::size_t slab = std::max<std::size_t>(512, total / 50);
  for (std::size_t first = 0; first < total; first += slab) {
    job.first = first;
    pool.run(std::min(slab, total - first), 8, &voxels, &job);
    if (progress) progress(std::min(first + slab, total), total);
  }
  map.solved = job.solved.load();
  return map;
}

}  // namespace ik6r
