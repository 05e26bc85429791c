#include "reachability_command.hpp"

#include <chrono>
#include <cstdio>
#include <vector>

#include "ik6r/batch.hpp"
#include "ik6r/batch_pool.hpp"
#include "ik6r/reachability.hpp"
#include "npy.hpp"
#include "progress.hpp"

namespace ik6r::cli {

Result<int> runReachabilityWith(const ArmDescription& d, const ReachabilityArgs& a) {
  BatchPool pool(a.threads);
  ReachabilityOptions o;
  o.voxel = a.voxel;
  o.orientations = a.orientations;
  o.check_limits = a.check_limits;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t voxels = 0;
  ReachabilityMap map;
  {
    Progress progress("ik6r reachability", 0, "voxels");
    map = reachabilityMap(d.arm, o, pool, [&](std::size_t done, std::size_t total) {
      voxels = total;
      progress.update(done);
    });
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Result<NpyWriter> out = NpyWriter::create(a.output, "<f4", {map.size(), 5});
  if (!out) return out.failure();
  std::vector<float> rows(5 * 4096);
  std::size_t reachable = 0;
  for (std::size_t i = 0; i < map.size(); i += 4096) {
    const std::size_t m = map.size() - i < 4096 ? map.size() - i : 4096;
    for (std::size_t k = 0; k < m; ++k) {
      const Vec3<double> c = map.centre(i + k);
      float* r = &rows[5 * k];
      r[0] = static_cast<float>(c.x);
      r[1] = static_cast<float>(c.y);
      r[2] = static_cast<float>(c.z);
      r[3] = map.fraction[i + k];
      r[4] = map.manipulability[i + k];
      reachable += map.fraction[i + k] > 0 ? 1 : 0;
    }
    if (const Result<> written = out->write(rows.data(), m); !written) return written.failure();
  }
  if (const Result<> closed = out->close(); !closed) return closed.failure();
  std::fprintf(stderr,
               "ik6r reachability: %s, %d x %d x %d voxels of %.3g m (%zu), %d orientations, %zu voxels reachable, "
               "%zu of %zu poses solved (the rest out of reach), %.2f s on %u thread(s) (batch path %s)\n",
               d.name.c_str(), map.nx, map.ny, map.nz, map.voxel, voxels, map.orientations, reachable, map.solved,
               map.size() * static_cast<std::size_t>(map.orientations), seconds, pool.threads(), to_string(batchPath()));
  return 0;
}

}  // namespace ik6r::cli
