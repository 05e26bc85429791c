#include "ik6r/server/reachability_cache.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "ik6r/batch_pool.hpp"
#include "ik6r/reachability.hpp"

namespace ik6r::server {

struct ReachabilityCache::State {
  Arm arm;
  ReachabilityOptions options;
  std::once_flag started;
  std::atomic<std::size_t> done{0}, total{0};
  std::mutex mutex;
  std::string ready;  // the serialised map, empty until computed
  std::string failed;
};

namespace {

// The reachable voxels only, as [x, y, z, fraction, |det J|] rows, 4-5 significant digits: the
// page draws them as points; the whole grid is `ik6r reachability --output map.npy`'s job.
std::string mapJson(const ReachabilityMap& m) {
  std::string s;
  s.reserve(64 + 48 * m.size() / 4);
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "{\"state\":\"ready\",\"voxel\":%.6g,\"orientations\":%d,\"grid\":[%d,%d,%d],\"columns\":[\"x\",\"y\",\"z\","
                "\"fraction\",\"manipulability\"],\"points\":[",
                m.voxel, m.orientations, m.nx, m.ny, m.nz);
  s += buf;
  bool first = true;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!(m.fraction[i] > 0)) continue;
    const Vec3<double> c = m.centre(i);
    std::snprintf(buf, sizeof buf, "%s[%.4f,%.4f,%.4f,%.4g,%.4g]", first ? "" : ",", c.x, c.y, c.z,
                  static_cast<double>(m.fraction[i]), static_cast<double>(m.manipulability[i]));
    s += buf;
    first = false;
  }
  s += "]}";
  return s;
}

void compute(const std::shared_ptr<ReachabilityCache::State>& st) {
  // Idle priority: the control loop, the bus and the sessions always run first. The pool's
  // threads (none with one thread) would inherit it.
  sched_param idle{};
  (void)pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
  std::string result, error;
  try {
    BatchPool pool(1);
    const ReachabilityMap map = reachabilityMap(st->arm, st->options, pool, [&](std::size_t done, std::size_t total) {
      st->total = total;
      st->done = done;
    });
    result = mapJson(map);
  } catch (const std::exception& e) {
    error = e.what();
    for (char& c : error)
      if (c == '"' || c == '\\' || static_cast<unsigned char>(c) < 0x20) c = '\'';
  }
  std::lock_guard lock(st->mutex);
  st->ready = std::move(result);
  st->failed = std::move(error);
}

}  // namespace

ReachabilityCache::ReachabilityCache(const Arm& arm, double voxel, int orientations) : state_(std::make_shared<State>()) {
  state_->arm = arm;
  state_->options.voxel = voxel;
  state_->options.orientations = orientations;
}

// The computing thread holds its own reference to the state and is detached: a server that
// shuts down mid-computation does not wait for it.
ReachabilityCache::~ReachabilityCache() = default;

ReachabilityCache::Answer ReachabilityCache::get() {
  std::call_once(state_->started, [st = state_] { std::thread([st] { compute(st); }).detach(); });
  std::lock_guard lock(state_->mutex);
  if (!state_->ready.empty()) return {200, state_->ready};
  if (!state_->failed.empty()) return {500, "{\"error\":{\"field\":\"reachability\",\"message\":\"" + state_->failed + "\"}}"};
  char buf[160];
  std::snprintf(buf, sizeof buf, "{\"state\":\"computing\",\"done\":%zu,\"total\":%zu}", state_->done.load(), state_->total.load());
  return {202, buf};
}

}  // namespace ik6r::server
