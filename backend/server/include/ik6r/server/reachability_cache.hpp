#pragma once
// GET /api/v1/reachability: the arm's reachability map (ik6r/reachability.hpp), computed once per
// server on the first request, in a thread of its own at idle priority with a one-thread pool,
// so that it never takes time from the control path. Until it is ready the route answers 202
// with the progress; then the map, serialised once.
#include <memory>
#include <string>

#include "ik6r/arm.hpp"

namespace ik6r::server {

class ReachabilityCache {
 public:
  explicit ReachabilityCache(const Arm& arm, double voxel = 0.05, int orientations = 200);
  ~ReachabilityCache();
  ReachabilityCache(const ReachabilityCache&) = delete;
  ReachabilityCache& operator=(const ReachabilityCache&) = delete;

  struct Answer {
    unsigned status;   // 200 ready, 202 computing
    std::string body;  // JSON
  };
  // Starts the computation on the first call; thread-safe.
  Answer get();

  struct State;  // shared with the computing thread, which may outlive this

 private:
  std::shared_ptr<State> state_;
};

}  // namespace ik6r::server
