// ik6r._ik6r: the solver for Python. numpy in and out, SI units (metres, radians), the dtype
// of the input (float64 or float32) picks the solver's precision and is the dtype of the output.
// The batch forms read the caller's arrays through their strides, whatever the layout (never a
// converted copy of the whole array), feed the solver's batch kernel in chunks that stay in L1,
// release the GIL while they solve and can split the rows over threads.
// The pure-Python side (python/ik6r/__init__.py) adds the Status and Flag enums; the stub
// python/ik6r/_ik6r.pyi documents every name here with its types.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/batch.hpp"
#include "ik6r/batch_pool.hpp"
#include "ik6r/forward.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/tolerance.hpp"

namespace py = pybind11;

namespace {

using ik6r::BasicArm;
using ik6r::Joints;
using ik6r::Pose;
using ik6r::Status;

// ---------------------------------------------------------------------------------------------
// The arm: the description as loaded and the solver's model in both precisions.

struct PyArm {
  ik6r::ArmDescription desc;
  BasicArm<double> d;
  BasicArm<float> f;

  explicit PyArm(ik6r::ArmDescription description)
      : desc(std::move(description)), d(desc.arm), f(desc.arm.cast<float>()) {}

  template <class S>
  const BasicArm<S>& model() const noexcept {
    if constexpr (sizeof(S) == 4) return f;
    else return d;
  }
};

// ---------------------------------------------------------------------------------------------
// Input arrays: float64 or float32 in native byte order are read where they lie; anything else
// array-like is converted to float64 first.

struct FloatArray {
  py::array a;
  bool f32 = false;
};

std::string typeName(py::handle obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }

FloatArray asFloatArray(py::handle obj, const char* name) {
  if (py::array_t<double>::check_(obj)) return {py::reinterpret_borrow<py::array>(obj), false};
  if (py::array_t<float>::check_(obj)) return {py::reinterpret_borrow<py::array>(obj), true};
  auto converted = py::array_t<double, py::array::forcecast>::ensure(obj);
  if (!converted) throw py::value_error(std::string(name) + ": expected an array of numbers, got " + typeName(obj));
  return {std::move(converted), false};
}

// The array in precision S: as it is when it already has that dtype, else a converted copy.
template <class S>
py::array inPrecision(const FloatArray& in, const char* name) {
  if (in.f32 == (sizeof(S) == 4)) return in.a;
  auto converted = py::array_t<S, py::array::forcecast>::ensure(in.a);
  if (!converted) throw py::value_error(std::string(name) + ": cannot be converted to the poses' dtype");
  return std::move(converted);
}

std::string shapeOf(const py::array& a) {
  std::ostringstream s;
  s << '(';
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i) << (a.ndim() == 1 ? "," : "");
  s << ')';
  return s.str();
}

template <class S>
inline S load(const char* p) noexcept {
  S v;
  std::memcpy(&v, p, sizeof(S));  // numpy data need not be aligned
  return v;
}

// How far a (4, 4) pose's last row may be from [0, 0, 0, 1]: the solver's rotation tolerance.
template <class S>
constexpr S kLastRowTolerance = ik6r::Tolerance<S>::rotation;

// A (3,4) or (4,4) pose at `p` with row and column strides in bytes.
template <class S>
struct PoseLayout {
  py::ssize_t row = 0, col = 0;
  bool four_rows = false;

  Pose<S> read(const char* p) const noexcept {
    Pose<S> r;
    for (int i = 0; i < 3; ++i) {
      const char* rp = p + i * row;
      r.R.m[i][0] = load<S>(rp);
      r.R.m[i][1] = load<S>(rp + col);
      r.R.m[i][2] = load<S>(rp + 2 * col);
    }
    r.p.x = load<S>(p + 3 * col);
    r.p.y = load<S>(p + row + 3 * col);
    r.p.z = load<S>(p + 2 * row + 3 * col);
    return r;
  }
  // A (4,4) pose's last row is [0, 0, 0, 1] within the solver's rotation tolerance.
  bool bottomRowOk(const char* p) const noexcept {
    if (!four_rows) return true;
    const S tol = kLastRowTolerance<S>;
    const char* b = p + 3 * row;
    return std::fabs(load<S>(b)) <= tol && std::fabs(load<S>(b + col)) <= tol &&
           std::fabs(load<S>(b + 2 * col)) <= tol && std::fabs(load<S>(b + 3 * col) - S(1)) <= tol;
  }
};

// Why the solver refused a pose (it only says invalid_pose): for the ValueError.
template <class S>
std::string poseProblem(const PoseLayout<S>& layout, const char* p) {
  const int rows = layout.four_rows ? 4 : 3;
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(load<S>(p + i * layout.row + j * layout.col))) return "contains NaN or infinity";
  if (!layout.bottomRowOk(p)) return "the last row of a 4x4 pose must be [0, 0, 0, 1]";
  const Pose<S> pose = layout.read(p);
  const S far = S(1e6);
  if (!(std::fabs(pose.p.x) <= far && std::fabs(pose.p.y) <= far && std::fabs(pose.p.z) <= far))
    return "the position is more than 1e6 m from the base";
  const auto c0 = pose.R.col(0), c1 = pose.R.col(1), c2 = pose.R.col(2);
  const double e[6] = {double(dot(c0, c0) - S(1)), double(dot(c1, c1) - S(1)), double(dot(c2, c2) - S(1)),
                       double(dot(c0, c1)), double(dot(c0, c2)), double(dot(c1, c2))};
  double worst = 0;
  for (double v : e) worst = std::max(worst, std::fabs(v));
  std::ostringstream s;
  s << "the rotation is not orthonormal and right-handed (max |R^T R - I| = " << worst
    << ", det = " << double(dot(c0, cross(c1, c2))) << "; the tolerance is 1e"
    << std::lround(std::log10(double(kLastRowTolerance<S>))) << ")";
  return s.str();
}

template <class S>
PoseLayout<S> poseLayout(const py::array& a, int first_axis) {
  PoseLayout<S> l;
  l.row = a.strides(first_axis);
  l.col = a.strides(first_axis + 1);
  l.four_rows = a.shape(first_axis) == 4;
  return l;
}

void checkPoseShape(const py::array& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 4 || (a.shape(0) != 4 && a.shape(0) != 3))
    throw py::value_error(std::string(name) + ": expected a (4, 4) or (3, 4) array, got shape " + shapeOf(a));
}

void checkPosesShape(const py::array& a, const char* name) {
  if (a.ndim() != 3 || a.shape(2) != 4 || (a.shape(1) != 4 && a.shape(1) != 3))
    throw py::value_error(std::string(name) + ": expected an (N, 4, 4) or (N, 3, 4) array, got shape " + shapeOf(a));
}

// Six joint values at `p` with a stride in bytes.
template <class S>
inline Joints<S> readJoints(const char* p, py::ssize_t stride) noexcept {
  Joints<S> q;
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = load<S>(p + i * stride);
  return q;
}

template <class S>
Joints<S> jointsArg(py::handle obj, const char* name) {
  const FloatArray in = asFloatArray(obj, name);
  const py::array a = inPrecision<S>(in, name);
  if (a.ndim() != 1 || a.shape(0) != 6)
    throw py::value_error(std::string(name) + ": expected a (6,) array, got shape " + shapeOf(a));
  const Joints<S> q = readJoints<S>(static_cast<const char*>(a.data()), a.strides(0));
  for (S v : q)
    if (!std::isfinite(v)) throw py::value_error(std::string(name) + ": contains NaN or infinity");
  return q;
}

// Seeds for a batch: none (zeros), one (6,) for every row, or (N, 6). stride 0 repeats a row.
template <class S>
struct SeedRows {
  py::array keep;  // holds the data alive
  const char* base = nullptr;
  py::ssize_t row = 0, col = 0;

  Joints<S> at(py::ssize_t i) const noexcept {
    if (!base) return Joints<S>{};
    return readJoints<S>(base + i * row, col);
  }
};

template <class S>
SeedRows<S> seedRows(py::handle obj, py::ssize_t n, const char* name, bool required) {
  SeedRows<S> r;
  if (obj.is_none()) {
    if (required) throw py::value_error(std::string(name) + ": required, an (N, 6) or (6,) array");
    return r;
  }
  r.keep = inPrecision<S>(asFloatArray(obj, name), name);
  const py::array& a = r.keep;
  if (a.ndim() == 1 && a.shape(0) == 6) {
    r.row = 0;
    r.col = a.strides(0);
  } else if (a.ndim() == 2 && a.shape(0) == n && a.shape(1) == 6) {
    r.row = a.strides(0);
    r.col = a.strides(1);
  } else {
    throw py::value_error(std::string(name) + ": expected a (" + std::to_string(n) + ", 6) or (6,) array, got shape " +
                          shapeOf(a));
  }
  r.base = static_cast<const char*>(a.data());
  return r;
}

// ---------------------------------------------------------------------------------------------
// Threads: the solver's BatchPool (ik6r/batch_pool.hpp), one per thread count asked for, started
// on first use and kept: no thread starts per call, and the rows go in chunks of kPoolGrain
// taken in turn from a shared counter, so a busy core takes fewer. threads = 0 means one per
// core; threads = 1, or a batch of one chunk, runs on the calling thread alone. Two Python
// threads calling with the same thread count take turns on its pool.

constexpr py::ssize_t kPoolGrain = 1024;

unsigned resolveThreads(int threads) {
  if (threads < 0) throw py::value_error("threads: must be >= 0 (0: one per core)");
  if (threads == 0) return std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(threads);
}

// Leaked on purpose: joining pool threads during static destruction would race the
// interpreter's exit. A forked child has none of the parent's threads, so it forgets the
// pools (without touching them: their locks may be held) and starts its own when asked.
std::map<unsigned, std::unique_ptr<ik6r::BatchPool>>* g_pools = nullptr;
void forgetPoolsInChild() noexcept { g_pools = nullptr; }

// With the GIL held (it serialises the creation).
ik6r::BatchPool* poolFor(unsigned threads, py::ssize_t n) {
  if (threads <= 1 || n <= kPoolGrain) return nullptr;
  static const int at_fork = pthread_atfork(nullptr, nullptr, forgetPoolsInChild);
  (void)at_fork;
  if (!g_pools) g_pools = new std::map<unsigned, std::unique_ptr<ik6r::BatchPool>>();
  auto& pool = (*g_pools)[threads];
  if (!pool) pool = std::make_unique<ik6r::BatchPool>(threads);
  return pool.get();
}

template <class F>
void parallelRows(ik6r::BatchPool* pool, py::ssize_t n, const F& body) {
  if (!pool) {
    body(py::ssize_t{0}, n);
    return;
  }
  pool->run(static_cast<std::size_t>(n), static_cast<std::size_t>(kPoolGrain),
            [](void* context, std::size_t b, std::size_t e) noexcept {
              (*static_cast<const F*>(context))(static_cast<py::ssize_t>(b), static_cast<py::ssize_t>(e));
            },
            const_cast<F*>(&body));
}

// ---------------------------------------------------------------------------------------------
// Results of the single calls. Arrays are made when a property is read, so a call that only
// looks at `best` or `overall` pays for no array it does not use.

py::object* g_status_enum = nullptr;  // ik6r.Status, set by __init__.py; leaked on purpose

py::object statusObject(Status s) {
  if (g_status_enum) return (*g_status_enum)(static_cast<int>(s));
  return py::int_(static_cast<int>(s));
}

template <class S>
py::array_t<S> jointsArray(const Joints<S>& q) {
  py::array_t<S> a(6);
  std::memcpy(a.mutable_data(), q.data(), sizeof(S) * 6);
  return a;
}

template <class S>
py::array_t<S> distanceArray(const ik6r::SingularityDistance<S>& d) {
  py::array_t<S> a(3);
  S* p = a.mutable_data();
  p[0] = d.shoulder;
  p[1] = d.elbow;
  p[2] = d.wrist;
  return a;
}

struct PySolutions {
  std::variant<ik6r::Solutions<double>, ik6r::Solutions<float>> sol;
  int best = -1;

  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), sol);
  }
};

struct PyNearest {
  std::variant<ik6r::Nearest<double>, ik6r::Nearest<float>> n;

  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), n);
  }
};

// ---------------------------------------------------------------------------------------------
// Forward kinematics.

template <class S>
void writePose(const Pose<S>& p, S* out) noexcept {  // row-major 4x4
  for (int i = 0; i < 3; ++i) {
    out[4 * i + 0] = p.R.m[i][0];
    out[4 * i + 1] = p.R.m[i][1];
    out[4 * i + 2] = p.R.m[i][2];
  }
  out[3] = p.p.x;
  out[7] = p.p.y;
  out[11] = p.p.z;
  out[12] = out[13] = out[14] = S(0);
  out[15] = S(1);
}

template <class S>
py::array fkOne(const PyArm& arm, py::handle q_obj) {
  const Joints<S> q = jointsArg<S>(q_obj, "q");
  py::array_t<S> out({4, 4});
  writePose(ik6r::forward(arm.model<S>(), q), out.mutable_data());
  return std::move(out);
}

template <class S>
py::array fkMany(const PyArm& arm, const py::array& q, int threads) {
  if (q.ndim() != 2 || q.shape(1) != 6)
    throw py::value_error("q: expected an (N, 6) array, got shape " + shapeOf(q));
  const py::ssize_t n = q.shape(0);
  const char* base = static_cast<const char*>(q.data());
  const py::ssize_t row = q.strides(0), col = q.strides(1);
  for (py::ssize_t i = 0; i < n; ++i) {
    const Joints<S> qi = readJoints<S>(base + i * row, col);
    for (S v : qi)
      if (!std::isfinite(v)) throw py::value_error("q[" + std::to_string(i) + "]: contains NaN or infinity");
  }
  py::array_t<S> out({n, py::ssize_t{4}, py::ssize_t{4}});
  S* o = out.mutable_data();
  ik6r::BatchPool* pool = poolFor(resolveThreads(threads), n);
  const BasicArm<S>& model = arm.model<S>();
  {
    py::gil_scoped_release nogil;
    parallelRows(pool, n, [&](py::ssize_t b, py::ssize_t e) noexcept {
      for (py::ssize_t i = b; i < e; ++i) writePose(ik6r::forward(model, readJoints<S>(base + i * row, col)), o + 16 * i);
    });
  }
  return std::move(out);
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics, one pose.

template <class S>
ik6r::Options<S> options(bool limits) noexcept {
  ik6r::Options<S> o;
  o.check_limits = limits;
  return o;
}

template <class S>
Pose<S> poseArg(const py::array& a, PoseLayout<S>& layout) {
  checkPoseShape(a, "pose");
  layout = poseLayout<S>(a, 0);
  const char* p = static_cast<const char*>(a.data());
  if (!layout.bottomRowOk(p)) throw py::value_error("pose: " + poseProblem(layout, p));
  return layout.read(p);
}

template <class S>
PySolutions ikOne(const PyArm& arm, const py::array& a, py::handle seed, bool limits) {
  PoseLayout<S> layout;
  const Pose<S> pose = poseArg<S>(a, layout);
  const Joints<S> q0 = seed.is_none() ? Joints<S>{} : jointsArg<S>(seed, "seed");
  const ik6r::Options<S> opt = options<S>(limits);
  PySolutions r{ik6r::inverse(arm.model<S>(), pose, q0, opt), -1};
  const auto& sol = std::get<ik6r::Solutions<S>>(r.sol);
  if (sol.status == Status::invalid_pose)
    throw py::value_error("pose: " + poseProblem(layout, static_cast<const char*>(a.data())));
  r.best = ik6r::nearest(sol, q0, opt).index;
  return r;
}

template <class S>
PyNearest nearestOne(const PyArm& arm, const py::array& a, py::handle seed, bool limits) {
  PoseLayout<S> layout;
  const Pose<S> pose = poseArg<S>(a, layout);
  const Joints<S> q0 = jointsArg<S>(seed, "seed");
  PyNearest r{ik6r::nearest(arm.model<S>(), pose, q0, options<S>(limits))};
  if (std::get<ik6r::Nearest<S>>(r.n).status == Status::invalid_pose)
    throw py::value_error("pose: " + poseProblem(layout, static_cast<const char*>(a.data())));
  return r;
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics, a batch: the solver's batch kernel (ik6r/batch.hpp: the poses in the
// SIMD lanes, bit for bit the single call by its contract), the GIL released while it runs.

template <class S>
struct PoseRows {
  const char* base = nullptr;
  py::ssize_t step = 0;  // bytes from one pose to the next
  PoseLayout<S> layout;
  const char* at(py::ssize_t i) const noexcept { return base + i * step; }
};

template <class S>
PoseRows<S> poseRows(const py::array& a) {
  checkPosesShape(a, "poses");
  PoseRows<S> r;
  r.base = static_cast<const char*>(a.data());
  r.step = a.strides(0);
  r.layout = poseLayout<S>(a, 1);
  return r;
}

// After a batch: a row the solver refused raises, naming the first such row.
template <class S>
void raiseForRow(const PoseRows<S>& rows, const SeedRows<S>& seeds, py::ssize_t i, Status why) {
  if (why == Status::invalid_seed)
    throw py::value_error((seeds.row == 0 ? std::string("seeds") : "seeds[" + std::to_string(i) + "]") +
                          ": contains NaN or infinity");
  throw py::value_error("poses[" + std::to_string(i) + "]: " + poseProblem(rows.layout, rows.at(i)));
}

inline bool refused(Status s) noexcept { return s == Status::invalid_pose || s == Status::invalid_seed; }

// namedtuples IkBatch(joints, status) and NearestBatch(joints, status, index); leaked on
// purpose (a static py::object would be released after the interpreter is gone).
py::object* g_batch_result = nullptr;
py::object* g_nearest_result = nullptr;

// out=: arrays the caller made (and may reuse chunk after chunk: a fresh result's pages cost
// the kernel a first touch). Each must be C-contiguous, writeable, of exactly this dtype and shape.
template <class T>
py::array_t<T> outArray(py::handle out, std::size_t i, std::vector<py::ssize_t> shape, const char* what) {
  const std::string name = "out[" + std::to_string(i) + "] (" + what + ")";
  py::tuple t = py::reinterpret_borrow<py::tuple>(out);
  py::handle a = t[i];
  if (!py::array_t<T>::check_(a))
    throw py::value_error(name + ": expected a numpy array of dtype " + std::string(py::str(py::dtype::of<T>())) +
                          ", got " + (py::isinstance<py::array>(a) ? std::string(py::str(py::reinterpret_borrow<py::array>(a).dtype()))
                                                                   : typeName(a)));
  auto arr = py::reinterpret_borrow<py::array_t<T>>(a);
  bool same = arr.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t k = 0; same && k < shape.size(); ++k) same = arr.shape(static_cast<py::ssize_t>(k)) == shape[k];
  if (!same) {
    std::string want = "(";
    for (std::size_t k = 0; k < shape.size(); ++k) want += (k ? ", " : "") + std::to_string(shape[k]);
    throw py::value_error(name + ": expected shape " + want + (shape.size() == 1 ? ",)" : ")") + ", got " + shapeOf(arr));
  }
  if (!(arr.flags() & py::array::c_style)) throw py::value_error(name + ": must be C-contiguous");
  if (!arr.writeable()) throw py::value_error(name + ": is read-only");
  return arr;
}

void checkOut(py::handle out, std::size_t n) {
  if (!py::isinstance<py::tuple>(out) || py::len(out) != n)
    throw py::value_error("out: expected a tuple of " + std::to_string(n) + " arrays");
}

ik6r::BatchPath batchPathArg(const std::string& name) {
  for (auto p : {ik6r::BatchPath::automatic, ik6r::BatchPath::portable, ik6r::BatchPath::avx2, ik6r::BatchPath::avx512})
    if (name == ik6r::to_string(p)) return p;
  throw py::value_error("_path: expected automatic, portable, avx2 or avx512, got '" + name + "'");
}

// The batch kernel (ik6r/batch.hpp) takes Pose<S>[n] and Joints<S>[n]: the rows go through it
// in chunks that stay in L1, each chunk's poses copied from the caller's array (any layout) into
// the solver's type, its seeds read in place where the caller's (N, 6) rows already are
// Joints<S>[n]. The joints and status come out straight into the (N, 8, 6) and (N, 8) arrays,
// which are the kernel's SlotArrays layout. A (4, 4) pose whose last row is not [0, 0, 0, 1]
// goes in as NaN, so the kernel refuses it as it refuses a bad rotation (and the batch raises).
constexpr py::ssize_t kChunk = 256;

template <class S>
void loadPoses(const PoseRows<S>& rows, py::ssize_t b, py::ssize_t m, Pose<S>* out) noexcept {
  const PoseLayout<S>& l = rows.layout;
  for (py::ssize_t k = 0; k < m; ++k) {
    const char* p = rows.at(b + k);
    Pose<S>& o = out[k];
    o = l.read(p);
    if (!l.bottomRowOk(p)) o.R.m[0][0] = std::numeric_limits<S>::quiet_NaN();
  }
}

template <class S>
const Joints<S>* loadSeeds(const SeedRows<S>& seeds, py::ssize_t b, py::ssize_t m, Joints<S>* buffer) noexcept {
  if (!seeds.base) return nullptr;
  const char* first = seeds.base + b * seeds.row;
  const bool in_place = seeds.row == py::ssize_t(sizeof(Joints<S>)) && seeds.col == py::ssize_t(sizeof(S)) &&
                        reinterpret_cast<std::uintptr_t>(first) % alignof(Joints<S>) == 0;
  if (in_place) return reinterpret_cast<const Joints<S>*>(first);
  for (py::ssize_t k = 0; k < m; ++k) buffer[k] = seeds.at(b + k);
  return buffer;
}

template <class S>
py::object ikMany(const PyArm& arm, const py::array& poses, py::handle seeds_obj, bool limits, int threads,
                  py::handle out, ik6r::BatchPath path) {
  static_assert(sizeof(Status) == 1, "Status is stored as uint8");
  const PoseRows<S> rows = poseRows<S>(poses);
  const py::ssize_t n = poses.shape(0);
  const SeedRows<S> seeds = seedRows<S>(seeds_obj, n, "seeds", false);
  ik6r::BatchPool* pool = poolFor(resolveThreads(threads), n);
  if (!out.is_none()) checkOut(out, 2);
  py::array_t<S> joints = out.is_none() ? py::array_t<S>({n, py::ssize_t{8}, py::ssize_t{6}})
                                        : outArray<S>(out, 0, {n, 8, 6}, "joints");
  py::array_t<std::uint8_t> status = out.is_none() ? py::array_t<std::uint8_t>({n, py::ssize_t{8}})
                                                   : outArray<std::uint8_t>(out, 1, {n, 8}, "status");
  S* q = joints.mutable_data();
  std::uint8_t* st = status.mutable_data();
  const BasicArm<S>& model = arm.model<S>();
  const ik6r::Options<S> opt = options<S>(limits);
  {
    py::gil_scoped_release nogil;
    parallelRows(pool, n, [&](py::ssize_t b, py::ssize_t e) noexcept {
      Pose<S> chunk[kChunk];
      Joints<S> seed_chunk[kChunk];
      for (py::ssize_t c = b; c < e; c += kChunk) {
        const py::ssize_t m = std::min(kChunk, e - c);
        loadPoses(rows, c, m, chunk);
        const Joints<S>* sd = loadSeeds(seeds, c, m, seed_chunk);
        ik6r::SlotArrays<S> dst;
        dst.q = q + 48 * c;
        dst.status = reinterpret_cast<Status*>(st + 8 * c);
        ik6r::inverseBatch(model, chunk, sd, static_cast<std::size_t>(m), dst, opt, path);
      }
    });
  }
  for (py::ssize_t i = 0; i < n; ++i)
    if (refused(static_cast<Status>(st[8 * i]))) raiseForRow(rows, seeds, i, static_cast<Status>(st[8 * i]));
  return (*g_batch_result)(std::move(joints), std::move(status));
}

template <class S>
py::object nearestMany(const PyArm& arm, const py::array& poses, py::handle seeds_obj, bool limits, int threads,
                       py::handle out, ik6r::BatchPath path) {
  const PoseRows<S> rows = poseRows<S>(poses);
  const py::ssize_t n = poses.shape(0);
  const SeedRows<S> seeds = seedRows<S>(seeds_obj, n, "seeds", true);
  ik6r::BatchPool* pool = poolFor(resolveThreads(threads), n);
  if (!out.is_none()) checkOut(out, 3);
  py::array_t<S> joints = out.is_none() ? py::array_t<S>({n, py::ssize_t{6}}) : outArray<S>(out, 0, {n, 6}, "joints");
  py::array_t<std::uint8_t> status =
      out.is_none() ? py::array_t<std::uint8_t>(n) : outArray<std::uint8_t>(out, 1, {n}, "status");
  py::array_t<std::int8_t> index =
      out.is_none() ? py::array_t<std::int8_t>(n) : outArray<std::int8_t>(out, 2, {n}, "index");
  S* q = joints.mutable_data();
  std::uint8_t* st = status.mutable_data();
  std::int8_t* ix = index.mutable_data();
  const BasicArm<S>& model = arm.model<S>();
  const ik6r::Options<S> opt = options<S>(limits);
  {
    py::gil_scoped_release nogil;
    parallelRows(pool, n, [&](py::ssize_t b, py::ssize_t e) noexcept {
      Pose<S> chunk[kChunk];
      Joints<S> seed_chunk[kChunk];
      ik6r::Nearest<S> result[kChunk];
      for (py::ssize_t c = b; c < e; c += kChunk) {
        const py::ssize_t m = std::min(kChunk, e - c);
        loadPoses(rows, c, m, chunk);
        const Joints<S>* sd = loadSeeds(seeds, c, m, seed_chunk);
        ik6r::nearestBatch(model, chunk, sd, static_cast<std::size_t>(m), result, opt, path);
        for (py::ssize_t k = 0; k < m; ++k) {
          const ik6r::Nearest<S>& r = result[k];
          std::memcpy(q + 6 * (c + k), r.solution.q.data(), sizeof(S) * 6);
          st[c + k] = static_cast<std::uint8_t>(r.status);
          ix[c + k] = static_cast<std::int8_t>(r.index);
        }
      }
    });
  }
  for (py::ssize_t i = 0; i < n; ++i)
    if (refused(static_cast<Status>(st[i]))) raiseForRow(rows, seeds, i, static_cast<Status>(st[i]));
  return (*g_nearest_result)(std::move(joints), std::move(status), std::move(index));
}

// ---------------------------------------------------------------------------------------------
// The C++ path timed on the same poses, for bench/python: the poses copied into the solver's
// own types first (not timed), then, as a C++ caller writes it, either a plain loop over
// inverse()/nearest() into a vector, or one call of the batch API (inverseBatch into
// SlotArrays, the (N, 8, 6) and (N, 8) layout; nearestBatch into Nearest[n]) into buffers
// allocated and touched before the clock starts. Returns the best of `repeat` runs in ns per pose.

template <class S>
double timeCpp(const PyArm& arm, const py::array& poses, py::handle seeds_obj, bool limits, bool nearest_only,
               bool batch, int repeat) {
  const PoseRows<S> rows = poseRows<S>(poses);
  const py::ssize_t n = poses.shape(0);
  const SeedRows<S> seeds = seedRows<S>(seeds_obj, n, "seeds", nearest_only);
  std::vector<Pose<S>> in(static_cast<std::size_t>(n));
  std::vector<Joints<S>> q0(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    in[static_cast<std::size_t>(i)] = rows.layout.read(rows.at(i));
    q0[static_cast<std::size_t>(i)] = seeds.at(i);
  }
  const BasicArm<S>& model = arm.model<S>();
  const ik6r::Options<S> opt = options<S>(limits);
  double best = 1e300;
  py::gil_scoped_release nogil;
  const auto clock = [&best](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count());
  };
  const std::size_t count = in.size();
  if (batch && nearest_only) {
    std::vector<ik6r::Nearest<S>> out(count);
    for (int r = 0; r < std::max(1, repeat); ++r)
      clock([&] { ik6r::nearestBatch(model, in.data(), q0.data(), count, out.data(), opt); });
  } else if (batch) {
    std::vector<S> q(count * 48, S(0));
    std::vector<Status> st(count * 8, Status::ok);
    for (int r = 0; r < std::max(1, repeat); ++r)
      clock([&] {
        ik6r::SlotArrays<S> dst;
        dst.q = q.data();
        dst.status = st.data();
        ik6r::inverseBatch(model, in.data(), q0.data(), count, dst, opt);
      });
  } else if (nearest_only) {
    std::vector<ik6r::Nearest<S>> out(count);
    for (int r = 0; r < std::max(1, repeat); ++r)
      clock([&] {
        for (std::size_t i = 0; i < count; ++i) out[i] = ik6r::nearest(model, in[i], q0[i], opt);
      });
  } else {
    std::vector<ik6r::Solutions<S>> out(count);
    for (int r = 0; r < std::max(1, repeat); ++r)
      clock([&] {
        for (std::size_t i = 0; i < count; ++i) out[i] = ik6r::inverse(model, in[i], q0[i], opt);
      });
  }
  return best / static_cast<double>(std::max<py::ssize_t>(1, n));
}

// What arm.ik(pose) does in C++ (all 8 slots and the best index), `calls` times on one pose:
// ns per call, the figure the Python call's overhead is measured against.
double timeCppSingle(const PyArm& arm, const py::array& pose, bool limits, long calls) {
  PoseLayout<double> layout;
  const Pose<double> p = poseArg<double>(pose, layout);
  const ik6r::Options<double> opt = options<double>(limits);
  const Joints<double> q0{};
  volatile int sink = 0;
  py::gil_scoped_release nogil;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < calls; ++i) {
    const ik6r::Solutions<double> sol = ik6r::inverse(arm.d, p, q0, opt);
    sink = sink + ik6r::nearest(sol, q0, opt).index;
  }
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(std::max(1L, calls));
}

// ---------------------------------------------------------------------------------------------
std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    PyErr_SetFromErrnoWithFilename(PyExc_OSError, path.c_str());
    throw py::error_already_set();
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Pickling (Dask sends arms to its workers): the description as JSON plus the model's numbers
// exactly, since the JSON's tool quaternion need not round-trip to the same bits.
py::tuple armState(const PyArm& arm) {
  const BasicArm<double>& a = arm.d;
  py::list nums;
  for (double v : {a.d1, a.a1, a.a2, a.a3, a.d4, a.d6}) nums.append(v);
  for (const auto* arr : {&a.direction, &a.offset, &a.lower, &a.upper})
    for (double v : *arr) nums.append(v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) nums.append(a.tool.R.m[i][j]);
  for (double v : {a.tool.p.x, a.tool.p.y, a.tool.p.z}) nums.append(v);
  py::list cont;
  for (bool c : a.continuous) cont.append(c);
  return py::make_tuple(ik6r::toJson(arm.desc), nums, cont);
}

PyArm armFromState(const py::tuple& t) {
  if (t.size() != 3) throw std::runtime_error("Arm: bad pickled state");
  ik6r::ArmDescription desc = ik6r::parseArmDescription(t[0].cast<std::string>());
  const auto nums = t[1].cast<std::vector<double>>();
  const auto cont = t[2].cast<std::vector<bool>>();
  if (nums.size() != 6 + 24 + 12 || cont.size() != 6) throw std::runtime_error("Arm: bad pickled state");
  BasicArm<double>& a = desc.arm;
  std::size_t k = 0;
  for (double* v : {&a.d1, &a.a1, &a.a2, &a.a3, &a.d4, &a.d6}) *v = nums[k++];
  for (auto* arr : {&a.direction, &a.offset, &a.lower, &a.upper})
    for (double& v : *arr) v = nums[k++];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.tool.R.m[i][j] = nums[k++];
  a.tool.p.x = nums[k++];
  a.tool.p.y = nums[k++];
  a.tool.p.z = nums[k++];
  for (std::size_t i = 0; i < 6; ++i) a.continuous[i] = cont[i];
  return PyArm(std::move(desc));
}

template <class S>
py::array_t<S> joints8(const ik6r::Solutions<S>& s) {
  py::array_t<S> a({8, 6});
  S* p = a.mutable_data();
  for (std::size_t k = 0; k < 8; ++k) std::memcpy(p + 6 * k, s.slot[k].q.data(), sizeof(S) * 6);
  return a;
}

template <class T, class S, class F>
py::array_t<T> perSlot(const ik6r::Solutions<S>& s, F&& f) {
  py::array_t<T> a(8);
  T* p = a.mutable_data();
  for (std::size_t k = 0; k < 8; ++k) p[k] = static_cast<T>(f(s.slot[k]));
  return a;
}

template <class S>
py::array_t<S> distances8(const ik6r::Solutions<S>& s) {
  py::array_t<S> a({8, 3});
  S* p = a.mutable_data();
  for (std::size_t k = 0; k < 8; ++k) {
    p[3 * k] = s.slot[k].distance.shoulder;
    p[3 * k + 1] = s.slot[k].distance.elbow;
    p[3 * k + 2] = s.slot[k].distance.wrist;
  }
  return a;
}

}  // namespace

PYBIND11_MODULE(_ik6r, m) {
  m.doc() =
      "The ik6r geometric inverse kinematics for 6R arms with a spherical wrist (compiled part; "
      "import ik6r instead). Units: metres and radians.";
#ifdef IK6R_VERSION
  m.attr("__version__") = IK6R_VERSION;
#endif

  py::list status_names;
  for (int s = 0; s <= static_cast<int>(Status::invalid_seed); ++s)
    status_names.append(ik6r::to_string(static_cast<Status>(s)));
  m.attr("_status_names") = status_names;
  py::dict flags;
  flags["near_shoulder_singularity"] = int(ik6r::kNearShoulderSingularity);
  flags["near_elbow_singularity"] = int(ik6r::kNearElbowSingularity);
  flags["near_wrist_singularity"] = int(ik6r::kNearWristSingularity);
  flags["shoulder_singular"] = int(ik6r::kShoulderSingular);
  flags["elbow_singular"] = int(ik6r::kElbowSingular);
  flags["wrist_singular"] = int(ik6r::kWristSingular);
  flags["approximate"] = int(ik6r::kApproximate);
  flags["outside_fold_limit"] = int(ik6r::kOutsideFoldLimit);
  m.attr("_flag_values") = flags;
  m.def("_set_status_enum", [](py::object cls) {
    if (!g_status_enum) g_status_enum = new py::object();
    *g_status_enum = std::move(cls);
  });

  const py::object namedtuple = py::module_::import("collections").attr("namedtuple");
  g_batch_result = new py::object(namedtuple("IkBatch", py::make_tuple("joints", "status")));
  g_batch_result->attr("__module__") = "ik6r";
  g_batch_result->attr("__doc__") =
      "arm.ik_batch's result: joints (N, 8, 6) in the poses' dtype, rad; status (N, 8) uint8 Status codes.";
  g_nearest_result = new py::object(namedtuple("NearestBatch", py::make_tuple("joints", "status", "index")));
  g_nearest_result->attr("__module__") = "ik6r";
  g_nearest_result->attr("__doc__") =
      "arm.nearest_batch's result: joints (N, 6) rad; status (N,) uint8 Status codes; index (N,) int8 slot, -1 if none.";
  m.attr("IkBatch") = *g_batch_result;
  m.attr("NearestBatch") = *g_nearest_result;

  py::class_<PySolutions>(m, "Solutions",
                          "All 8 inverse-kinematics slots of one pose (arm.ik). Slot index = 4*shoulder + 2*elbow + "
                          "wrist (shoulder 0 front, elbow 0 up, wrist 0 no flip).")
      .def_property_readonly(
          "joints", [](const PySolutions& r) { return r.visit([](const auto& s) -> py::array { return joints8(s); }); },
          "(8, 6) joint values of each slot, rad (the pose's dtype).")
      .def_property_readonly(
          "status",
          [](const PySolutions& r) {
            return r.visit([](const auto& s) { return perSlot<std::uint8_t>(s, [](const auto& x) { return x.status; }); });
          },
          "(8,) uint8 Status code of each slot.")
      .def_property_readonly(
          "flags",
          [](const PySolutions& r) {
            return r.visit([](const auto& s) { return perSlot<std::uint16_t>(s, [](const auto& x) { return x.flags; }); });
          },
          "(8,) uint16 Flag bits of each slot.")
      .def_property_readonly(
          "limit_mask",
          [](const PySolutions& r) {
            return r.visit(
                [](const auto& s) { return perSlot<std::uint8_t>(s, [](const auto& x) { return x.limit_mask; }); });
          },
          "(8,) uint8: bit i set when joint i+1 is outside its limits.")
      .def_property_readonly(
          "distance", [](const PySolutions& r) { return r.visit([](const auto& s) -> py::array { return distances8(s); }); },
          "(8, 3) singularity distances of each slot: shoulder (m, wrist point to axis 1), elbow (m, from the "
          "stretched or folded bound, < 0 outside), wrist (|sin phi5|).")
      .def_property_readonly(
          "valid",
          [](const PySolutions& r) {
            return r.visit([](const auto& s) { return perSlot<bool>(s, [](const auto& x) { return x.valid(); }); });
          },
          "(8,) bool: the slot is an exact solution within the limits (status OK).")
      .def_property_readonly(
          "overall", [](const PySolutions& r) { return r.visit([](const auto& s) { return statusObject(s.status); }); },
          "Status of the pose: OK if any slot is OK, else the best reason.")
      .def_property_readonly(
          "workspace_margin", [](const PySolutions& r) { return r.visit([](const auto& s) { return double(s.workspace_margin); }); },
          "m; < 0 outside the workspace.")
      .def_readonly("best", &PySolutions::best,
                    "The slot nearest the seed (least joint motion, the solver's subgroup order), -1 if none.")
      .def_property_readonly(
          "best_joints",
          [](const PySolutions& r) -> py::object {
            if (r.best < 0) return py::none();
            return r.visit([&](const auto& s) -> py::object { return jointsArray(s.slot[static_cast<std::size_t>(r.best)].q); });
          },
          "(6,) joints of the best slot, rad; None if there is none.")
      .def("__len__", [](const PySolutions&) { return 8; })
      .def("__repr__", [](const PySolutions& r) {
        return r.visit([&](const auto& s) {
          std::string out = "Solutions(overall=" + std::string(ik6r::to_string(s.status)) + ", best=" +
                            std::to_string(r.best) + ", status=[";
          for (std::size_t k = 0; k < 8; ++k) out += std::string(k ? ", " : "") + ik6r::to_string(s.slot[k].status);
          return out + "])";
        });
      });

  py::class_<PyNearest>(m, "Nearest", "The solution with the least joint motion from the seed (arm.nearest).")
      .def_property_readonly(
          "joints", [](const PyNearest& r) { return r.visit([](const auto& n) -> py::array { return jointsArray(n.solution.q); }); },
          "(6,) joint values, rad (the pose's dtype).")
      .def_property_readonly(
          "status", [](const PyNearest& r) { return r.visit([](const auto& n) { return statusObject(n.status); }); },
          "Status of the chosen solution (OK: exact and within the limits).")
      .def_property_readonly(
          "index", [](const PyNearest& r) { return r.visit([](const auto& n) { return n.index; }); },
          "Its slot in arm.ik's order, -1 if none.")
      .def_property_readonly(
          "flags", [](const PyNearest& r) { return r.visit([](const auto& n) { return int(n.solution.flags); }); },
          "Flag bits.")
      .def_property_readonly(
          "limit_mask", [](const PyNearest& r) { return r.visit([](const auto& n) { return int(n.solution.limit_mask); }); },
          "Bit i set when joint i+1 is outside its limits.")
      .def_property_readonly(
          "distance",
          [](const PyNearest& r) { return r.visit([](const auto& n) -> py::array { return distanceArray(n.solution.distance); }); },
          "(3,) singularity distances: shoulder (m), elbow (m), wrist (|sin phi5|).")
      .def("__repr__", [](const PyNearest& r) {
        return r.visit([](const auto& n) {
          std::ostringstream s;
          s << "Nearest(status=" << ik6r::to_string(n.status) << ", index=" << n.index << ", joints=[";
          for (std::size_t i = 0; i < 6; ++i) s << (i ? ", " : "") << double(n.solution.q[i]);
          s << "])";
          return s.str();
        });
      });

  py::class_<PyArm>(m, "Arm",
                    "A 6R arm with a spherical wrist: its kinematic model, joint limits and names. Immutable; "
                    "safe to share between threads.")
      .def_static(
          "preset",
          [](const std::string& name) {
            try {
              return PyArm(ik6r::presetArmDescription(name));
            } catch (const std::invalid_argument& e) {
              throw py::value_error(std::string("name: ") + e.what());
            }
          },
          py::arg("name"), "A built-in arm: 'paper', 'kuka-kr6-r700' or 'abb-irb2400'.")
      .def_static(
          "from_file",
          [](py::object path) {
            const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
            const std::string text = readFile(p);
            try {
              return PyArm(ik6r::parseArmDescription(text));
            } catch (const std::exception& e) {
              throw py::value_error(p + ": " + e.what());
            }
          },
          py::arg("path"), "An arm description file (JSON, the format of solver/arms/*.json).")
      .def_static(
          "presets",
          [] {
            py::list l;
            for (const char* n : ik6r::presetNames()) l.append(n);
            return l;
          },
          "The names Arm.preset accepts.")
      .def_property_readonly("name", [](const PyArm& a) { return a.desc.name; })
      .def_property_readonly("title", [](const PyArm& a) { return a.desc.title; })
      .def_property_readonly("joint_names", [](const PyArm& a) {
        py::list l;
        for (const auto& n : a.desc.joint_names) l.append(n);
        return py::tuple(l);
      })
      .def_property_readonly(
          "lower", [](const PyArm& a) { return jointsArray(a.d.lower); }, "(6,) lower joint limits, rad.")
      .def_property_readonly(
          "upper", [](const PyArm& a) { return jointsArray(a.d.upper); }, "(6,) upper joint limits, rad.")
      .def_property_readonly(
          "continuous",
          [](const PyArm& a) {
            py::list l;
            for (bool c : a.d.continuous) l.append(c);
            return py::tuple(l);
          },
          "Per joint: True when it has no limits.")
      .def_property_readonly(
          "max_velocity", [](const PyArm& a) { return jointsArray(a.desc.max_velocity); }, "(6,) rad/s.")
      .def_property_readonly(
          "max_acceleration", [](const PyArm& a) { return jointsArray(a.desc.max_acceleration); }, "(6,) rad/s^2.")
      .def_property_readonly(
          "geometry",
          [](const PyArm& a) {
            py::dict g;
            g["d1"] = a.d.d1;
            g["a1"] = a.d.a1;
            g["a2"] = a.d.a2;
            g["a3"] = a.d.a3;
            g["d4"] = a.d.d4;
            g["d6"] = a.d.d6;
            return g;
          },
          "The paper's lengths d1, a1, a2, a3, d4, d6 in metres.")
      .def("to_json", [](const PyArm& a) { return ik6r::toJson(a.desc); }, "The description as an arm file (JSON).")
      .def(
          "fk",
          [](const PyArm& a, py::handle q) {
            const FloatArray in = asFloatArray(q, "q");
            return in.f32 ? fkOne<float>(a, in.a) : fkOne<double>(a, in.a);
          },
          py::arg("q"), "Flange pose (4, 4) for the joint values q (6,), rad; float32 q gives a float32 pose.")
      .def(
          "fk_batch",
          [](const PyArm& a, py::handle q, int threads) {
            const FloatArray in = asFloatArray(q, "q");
            return in.f32 ? fkMany<float>(a, in.a, threads) : fkMany<double>(a, in.a, threads);
          },
          py::arg("q"), py::kw_only(), py::arg("threads") = 1,
          "Flange poses (N, 4, 4) for joint rows q (N, 6), rad. The GIL is released.")
      .def(
          "ik",
          [](const PyArm& a, py::handle pose, py::handle seed, bool limits) {
            const FloatArray in = asFloatArray(pose, "pose");
            return in.f32 ? ikOne<float>(a, in.a, seed, limits) : ikOne<double>(a, in.a, seed, limits);
          },
          py::arg("pose"), py::arg("seed") = py::none(), py::arg("limits") = true,
          "All 8 solutions for a flange pose (4, 4) or (3, 4) in metres. seed (6,), rad, defaults to zeros: "
          "it holds the angles at singularities, picks the turn of continuous joints and chooses `best`. "
          "limits=False leaves slots outside the joint limits OK. Raises ValueError for a bad pose or seed.")
      .def(
          "nearest",
          [](const PyArm& a, py::handle pose, py::handle seed, bool limits) {
            const FloatArray in = asFloatArray(pose, "pose");
            return in.f32 ? nearestOne<float>(a, in.a, seed, limits) : nearestOne<double>(a, in.a, seed, limits);
          },
          py::arg("pose"), py::arg("seed"), py::arg("limits") = true,
          "The solution with the least joint motion from seed (6,), rad, for a pose (4, 4) or (3, 4).")
      .def(
          "ik_batch",
          [](const PyArm& a, py::handle poses, py::handle seeds, bool limits, int threads, py::handle out,
             const std::string& path) {
            const FloatArray in = asFloatArray(poses, "poses");
            const ik6r::BatchPath p = batchPathArg(path);
            return in.f32 ? ikMany<float>(a, in.a, seeds, limits, threads, out, p)
                          : ikMany<double>(a, in.a, seeds, limits, threads, out, p);
          },
          py::arg("poses"), py::arg("seeds") = py::none(), py::kw_only(), py::arg("limits") = true,
          py::arg("threads") = 1, py::arg("out") = py::none(), py::arg("_path") = "automatic",
          "All 8 solutions of each pose of an (N, 4, 4) or (N, 3, 4) float64 or float32 array: IkBatch(joints "
          "(N, 8, 6), status (N, 8) uint8), bit for bit what arm.ik gives pose by pose. seeds: None, (6,) or "
          "(N, 6). threads: 1 (default), n, or 0 for one per core. out=(joints, status): arrays to write into "
          "(C-contiguous, the result's dtype and shape). The GIL is released while it solves.")
      .def(
          "nearest_batch",
          [](const PyArm& a, py::handle poses, py::handle seeds, bool limits, int threads, py::handle out,
             const std::string& path) {
            const FloatArray in = asFloatArray(poses, "poses");
            const ik6r::BatchPath p = batchPathArg(path);
            return in.f32 ? nearestMany<float>(a, in.a, seeds, limits, threads, out, p)
                          : nearestMany<double>(a, in.a, seeds, limits, threads, out, p);
          },
          py::arg("poses"), py::arg("seeds"), py::kw_only(), py::arg("limits") = true, py::arg("threads") = 1,
          py::arg("out") = py::none(), py::arg("_path") = "automatic",
          "The nearest solution of each pose: NearestBatch(joints (N, 6), status (N,) uint8, index (N,) int8) "
          "for poses (N, 4, 4) or (N, 3, 4) and seeds (N, 6) or (6,); out=(joints, status, index) as for ik_batch. "
          "The GIL is released while it solves.")
      .def("__repr__", [](const PyArm& a) { return "Arm('" + a.desc.name + "')"; })
      .def(py::pickle([](const PyArm& a) { return armState(a); },
                      [](const py::tuple& t) { return armFromState(t); }));

  py::module_ bench = m.def_submodule("_bench", "The C++ path timed from Python (bench/python).");
  bench.def(
      "time_cpp",
      [](const PyArm& a, py::handle poses, py::handle seeds, bool limits, bool nearest_only, bool batch, int repeat) {
        const FloatArray in = asFloatArray(poses, "poses");
        return in.f32 ? timeCpp<float>(a, in.a, seeds, limits, nearest_only, batch, repeat)
                      : timeCpp<double>(a, in.a, seeds, limits, nearest_only, batch, repeat);
      },
      py::arg("arm"), py::arg("poses"), py::arg("seeds") = py::none(), py::arg("limits") = true,
      py::arg("nearest") = false, py::arg("batch") = false, py::arg("repeat") = 3,
      "ns per pose of a C++ loop over inverse() (or nearest()) on these poses, or with batch=True of one "
      "inverseBatch() (nearestBatch()) call, best of `repeat`.");
  bench.def(
      "batch_path", [] { return std::string(ik6r::to_string(ik6r::batchPath())); },
      "The instruction set the batch kernel runs on here: avx512, avx2 or portable.");
  bench.def(
      "batch_paths",
      [] {
        py::list l;
        for (auto p : {ik6r::BatchPath::portable, ik6r::BatchPath::avx2, ik6r::BatchPath::avx512})
          if (ik6r::batchPathAvailable(p)) l.append(ik6r::to_string(p));
        return l;
      },
      "The batch kernels that can run here (the _path= of ik_batch and nearest_batch).");
  bench.def(
      "time_cpp_single",
      [](const PyArm& a, py::handle pose, bool limits, long calls) {
        const FloatArray in = asFloatArray(pose, "pose");
        return timeCppSingle(a, inPrecision<double>(in, "pose"), limits, calls);
      },
      py::arg("arm"), py::arg("pose"), py::arg("limits") = true, py::arg("calls") = 100000,
      "ns per call of what arm.ik(pose) runs in C++ (inverse() and the best slot), on one pose.");
}
