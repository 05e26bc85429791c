// Prints a digest of the solver's result bits over the paper's data set (and the presets, with
// limits, outside the workspace, near singularities): one line per path. Built twice, against
// the solver as shipped and against a copy built with -march=native; the test
// solver.native_same_bits compares the two outputs line by line, and each output holds the SIMD,
// portable and batch lines equal within it.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "ik6r/batch.hpp"
#include "solver_test_util.hpp"

namespace {

using namespace ik6r;

struct Digest {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  template <class S>
  void slot(const Slot<S>& s) {
    bytes(s.q.data(), sizeof(S) * 6);
    const unsigned char st = static_cast<unsigned char>(s.status), m = s.limit_mask;
    bytes(&st, 1);
    bytes(&s.flags, 2);
    bytes(&m, 1);
    bytes(&s.distance.shoulder, sizeof(S));
    bytes(&s.distance.elbow, sizeof(S));
    bytes(&s.distance.wrist, sizeof(S));
  }
  template <class S>
  void all(const Solutions<S>& s) {
    for (const auto& k : s.slot) slot(k);
    const unsigned char st = static_cast<unsigned char>(s.status);
    bytes(&st, 1);
    bytes(&s.workspace_margin, sizeof(S));
  }
};

template <class S>
void run(const char* scalar) {
  std::vector<Pose<S>> poses;
  std::vector<Joints<S>> seeds;
  std::vector<BasicArm<S>> arms;
  paper::Rng rng(99);
  const std::size_t n = test::sampleCount(20000);
  for (int a = 0; a < 3; ++a) arms.push_back(test::preset(a).cast<S>());
  for (std::size_t i = 0; i < n; ++i) {
    const BasicArm<S>& arm = arms[i % 3];
    Joints<S> q{}, seed{};
    const Joints<double> qd = paper::randomJoints(rng), sd = paper::randomJoints(rng);
    for (std::size_t k = 0; k < 6; ++k) {
      q[k] = static_cast<S>(qd[k]);
      seed[k] = i % 2 ? static_cast<S>(sd[k]) : q[k];
    }
    if (i % 13 == 0) q[4] = S(0);
    if (i % 17 == 0) q[4] = S(1e-5);
    Pose<S> pose = forward(arm, q);
    const double scale[] = {1.0, 1.0, 1.0, 1.3, 0.2};
    pose.p = static_cast<S>(scale[i % 5]) * pose.p;
    poses.push_back(pose);
    seeds.push_back(seed);
  }
  for (bool limits : {false, true}) {
    Digest simd, portable, batch, near, near_portable, near_batch;
    Options<S> o;
    o.check_limits = limits;
    Options<S> p = o;
    p.simd = false;
    std::vector<Solutions<S>> out(n);
    std::vector<Nearest<S>> nb(n);
    for (int a = 0; a < 3; ++a) {
      // One arm's poses, in order, through the batch.
      std::vector<Pose<S>> ap;
      std::vector<Joints<S>> as;
      for (std::size_t i = static_cast<std::size_t>(a); i < n; i += 3) {
        ap.push_back(poses[i]);
        as.push_back(seeds[i]);
      }
      inverseBatch(arms[static_cast<std::size_t>(a)], ap.data(), as.data(), ap.size(), out.data(), o);
      nearestBatch(arms[static_cast<std::size_t>(a)], ap.data(), as.data(), ap.size(), nb.data(), o);
      for (std::size_t i = 0; i < ap.size(); ++i) {
        batch.all(out[i]);
        near_batch.slot(nb[i].solution);
        simd.all(inverse(arms[static_cast<std::size_t>(a)], ap[i], as[i], o));
        portable.all(inverse(arms[static_cast<std::size_t>(a)], ap[i], as[i], p));
        near.slot(nearest(arms[static_cast<std::size_t>(a)], ap[i], as[i], o).solution);
        near_portable.slot(nearest(arms[static_cast<std::size_t>(a)], ap[i], as[i], p).solution);  // the pruned search
      }
    }
    const char* l = limits ? "limits" : "no-limits";
    std::printf("%s %s inverse-simd %016llx\n", scalar, l, static_cast<unsigned long long>(simd.h));
    std::printf("%s %s inverse-portable %016llx\n", scalar, l, static_cast<unsigned long long>(portable.h));
    std::printf("%s %s inverse-batch %016llx\n", scalar, l, static_cast<unsigned long long>(batch.h));
    std::printf("%s %s nearest %016llx\n", scalar, l, static_cast<unsigned long long>(near.h));
    std::printf("%s %s nearest-portable %016llx\n", scalar, l, static_cast<unsigned long long>(near_portable.h));
    std::printf("%s %s nearest-batch %016llx\n", scalar, l, static_cast<unsigned long long>(near_batch.h));
  }
}

}  // namespace

int main() {
  std::printf("batch path %s\n", to_string(ik6r::batchPath()));
  run<double>("double");
  run<float>("float");
  return 0;
}
