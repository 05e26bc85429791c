// Instructions per pose, deterministic: one row of bench_solver's data set (4096 poses, seeds the
// generating joints) solved once inside valgrind --tool=callgrind, counted from the row's own
// function down (bench/solver/instructions.sh runs every row and divides).
//   bench_solver_count ROW   with ROW one of the names printed by `bench_solver_count list`
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "ik6r/batch.hpp"

namespace {

using namespace ik6r;
using bench::dataSet;
using bench::kPoses;

template <class S, bool within>
struct Row {
  const bench::DataSet<S>& d = dataSet<S, within>();
  std::vector<Solutions<S>> all = std::vector<Solutions<S>>(kPoses);
  std::vector<Nearest<S>> near = std::vector<Nearest<S>>(kPoses);
  std::vector<S> q = std::vector<S>(48 * kPoses);
  std::vector<Status> status = std::vector<Status>(8 * kPoses);
};

// Each counted body is its own function (callgrind's --toggle-collect names it).
template <class S>
__attribute__((noinline)) void countSingleAll(Row<S, false>& r, const Options<S>& o) {
  for (std::size_t i = 0; i < kPoses; ++i) r.all[i] = inverse(r.d.arm, r.d.poses[i], r.d.joints[i], o);
}
template <class S, bool within>
__attribute__((noinline)) void countSingleNearest(Row<S, within>& r, const Options<S>& o) {
  for (std::size_t i = 0; i < kPoses; ++i) r.near[i] = nearest(r.d.arm, r.d.poses[i], r.d.joints[i], o);
}
template <class S>
__attribute__((noinline)) void countBatchAll(Row<S, false>& r, const Options<S>& o) {
  inverseBatch(r.d.arm, r.d.poses.data(), r.d.joints.data(), kPoses, r.all.data(), o);
}
template <class S>
__attribute__((noinline)) void countBatchArrays(Row<S, false>& r, const Options<S>& o) {
  inverseBatch(r.d.arm, r.d.poses.data(), r.d.joints.data(), kPoses, SlotArrays<S>{r.q.data(), r.status.data()}, o);
}
template <class S, bool within>
__attribute__((noinline)) void countBatchNearest(Row<S, within>& r, const Options<S>& o) {
  nearestBatch(r.d.arm, r.d.poses.data(), r.d.joints.data(), kPoses, r.near.data(), o);
}

template <class S>
Options<S> options(bool limits) {
  Options<S> o;
  o.check_limits = limits;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const char* rows[] = {"inverse_all/double", "inverse_all_limits/double", "nearest/double", "nearest_limits_inside/double",
                        "inverse_all/float", "nearest/float", "batch_all/double", "batch_all_limits/double",
                        "batch_all_arrays/double", "batch_nearest/double", "batch_nearest_limits_inside/double",
                        "batch_all/float", "batch_nearest/float"};
  if (argc != 2 || !std::strcmp(argv[1], "list")) {
    for (const char* r : rows) std::printf("%s\n", r);
    return argc == 2 ? 0 : 2;
  }
  const std::string row = argv[1];
  Row<double, false> d;
  Row<double, true> di;
  Row<float, false> f;
  if (row == "inverse_all/double") countSingleAll(d, options<double>(false));
  else if (row == "inverse_all_limits/double") countSingleAll(d, options<double>(true));
  else if (row == "nearest/double") countSingleNearest(d, options<double>(false));
  else if (row == "nearest_limits_inside/double") countSingleNearest(di, options<double>(true));
  else if (row == "inverse_all/float") countSingleAll(f, options<float>(false));
  else if (row == "nearest/float") countSingleNearest(f, options<float>(false));
  else if (row == "batch_all/double") countBatchAll(d, options<double>(false));
  else if (row == "batch_all_limits/double") countBatchAll(d, options<double>(true));
  else if (row == "batch_all_arrays/double") countBatchArrays(d, options<double>(false));
  else if (row == "batch_nearest/double") countBatchNearest(d, options<double>(false));
  else if (row == "batch_nearest_limits_inside/double") countBatchNearest(di, options<double>(true));
  else if (row == "batch_all/float") countBatchAll(f, options<float>(false));
  else if (row == "batch_nearest/float") countBatchNearest(f, options<float>(false));
  else {
    std::fprintf(stderr, "bench_solver_count: unknown row '%s' (list: bench_solver_count list)\n", argv[1]);
    return 2;
  }
  std::printf("%zu poses\n", kPoses);
  return 0;
}
