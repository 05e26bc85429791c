// `ik6r batch` (see batch_command.hpp): rows in, chunks through the batch API on a thread pool,
// rows out in the same order. Memory is a chunk's, whatever the file's size.
#include "batch_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "ik6r/batch.hpp"
#include "ik6r/batch_pool.hpp"
#include "ik6r/wire/pose_convert.hpp"
#include "npy.hpp"
#include "progress.hpp"

namespace ik6r::cli {
namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string statusPath(const BatchArgs& a) {
  if (a.status) return *a.status;
  const std::string& out = *a.output;
  return out.substr(0, out.size() - 4) + ".status.npy";
}

// One output row of the CSV form: the nearest solution's status and joints.
template <class S>
void csvRow(std::FILE* out, const Nearest<S>& n) {
  if (n.index < 0) {
    std::fprintf(out, "%s,,,,,,\n", to_string(n.status));
    return;
  }
  std::fprintf(out, "%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", to_string(n.status), static_cast<double>(n.solution.q[0]),
               static_cast<double>(n.solution.q[1]), static_cast<double>(n.solution.q[2]), static_cast<double>(n.solution.q[3]),
               static_cast<double>(n.solution.q[4]), static_cast<double>(n.solution.q[5]));
}

// A CSV output: stdout, or a file of its own that a return before the end closes.
struct CloseUnlessStdout {
  void operator()(std::FILE* f) const noexcept {
    if (f != stdout) std::fclose(f);
  }
};
using CsvOutput = std::unique_ptr<std::FILE, CloseUnlessStdout>;

// `path` ("-" or none: stdout) opened for the CSV rows.
Result<CsvOutput> openCsvOutput(const std::optional<std::string>& path) {
  if (!path || *path == "-") return CsvOutput(stdout);
  CsvOutput out(std::fopen(path->c_str(), "w"));
  if (!out) return runFailure("cannot open output '" + *path + "'");
  return Result<CsvOutput>(std::move(out));
}

// Closes the output at the end of a run, so that a write that failed is reported.
Result<> closeCsvOutput(CsvOutput out, const std::optional<std::string>& path) {
  std::FILE* f = out.release();
  if (f != stdout && std::fclose(f) != 0) return runFailure("cannot write output '" + *path + "'");
  return Done{};
}

struct Counts {
  std::size_t rows = 0, bad = 0, unsolved = 0;
};

// ---- CSV in -------------------------------------------------------------------------------

// Parses one CSV row as the command always has: 12 numbers (a 3 x 4 pose by rows) or 18 (and
// 6 seed joints), separated by commas, semicolons, spaces or tabs. Returns the reason it is not
// one, or "" (and `header` when it is the first row and not numbers).
std::string parseCsvRow(std::string& line, std::size_t row, bool& header, Pose<double>& pose, Joints<double>& seed) {
  header = false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.find_first_not_of(" \t") == std::string::npos) return "empty row";
  double v[18];
  std::size_t count = 0;
  std::string err;
  std::size_t pos = 0;
  while (pos <= line.size()) {
    std::size_t next = line.find_first_of(",; \t", pos);
    if (next == std::string::npos) next = line.size();
    const std::string cell = line.substr(pos, next - pos);
    pos = next + 1;
    if (cell.empty()) continue;
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (end != cell.c_str() + cell.size()) {
      err = "'" + cell + "' is not a number";
      break;
    }
    if (!std::isfinite(x)) {
      err = "'" + cell + "' is not finite";
      break;
    }
    if (count < 18) v[count] = x;
    ++count;
  }
  if (row == 1 && !err.empty()) {
    header = true;
    return err;
  }
  if (err.empty() && count != 12 && count != 18)
    err = "expected 12 numbers (or 18 with seed joints), got " + std::to_string(count);
  if (!err.empty()) return err;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pose.R.m[i][j] = v[4 * i + j];
  pose.p = {v[3], v[7], v[11]};
  seed = Joints<double>{};
  if (count == 18)
    for (std::size_t i = 0; i < 6; ++i) seed[i] = v[12 + i];
  return server::checkRotation(pose.R).message;
}

// The CSV input is read with iostreams, which do not throw (no exceptions() mask is set): a
// file that cannot be opened is a Failure here, a row that cannot be read a line on stderr.
Result<int> runCsv(const ArmDescription& d, const Options<double>& opt, const BatchArgs& a, BatchPool& pool) {
  if (a.all) return usageError("--all: needs an .npy output (N x 8 x 6 joints and N x 8 status)");
  if (a.seeds) return usageError("--seeds: only with an .npy input (a CSV row carries its own seed)");
  std::ifstream fin;
  std::istream* in = &std::cin;
  if (a.input != "-") {
    fin.open(a.input);
    if (!fin) return runFailure("cannot open input '" + a.input + "'");
    in = &fin;
  }
  Result<CsvOutput> opened = openCsvOutput(a.output);
  if (!opened) return opened.failure();
  CsvOutput out = std::move(*opened);
  std::fputs("status,q1,q2,q3,q4,q5,q6\n", out.get());
  // A chunk of rows: the good ones go to the solver together, every row comes out in order.
  const std::size_t chunk = a.chunk;
  std::vector<Pose<double>> poses;
  std::vector<Joints<double>> seeds;
  std::vector<Nearest<double>> best(chunk);
  std::vector<std::string> errors;  // per row of the chunk: "" solved, else the reason
  std::vector<bool> skip;           // the header row: no output
  poses.reserve(chunk);
  seeds.reserve(chunk);
  errors.reserve(chunk);
  Counts c;
  Progress progress("ik6r batch", 0);
  std::string line;
  bool more = true;
  while (more) {
    poses.clear();
    seeds.clear();
    errors.clear();
    skip.clear();
    while (errors.size() < chunk && (more = static_cast<bool>(std::getline(*in, line)))) {
      ++c.rows;
      Pose<double> pose;
      Joints<double> seed{};
      bool header = false;
      std::string err = parseCsvRow(line, c.rows, header, pose, seed);
      skip.push_back(header);
      if (err.empty()) {
        poses.push_back(pose);
        seeds.push_back(seed);
      }
      errors.push_back(header ? std::string() : err);
    }
    nearestBatch(pool, d.arm, poses.data(), seeds.data(), poses.size(), best.data(), opt);
    std::size_t k = 0;
    for (std::size_t r = 0; r < errors.size(); ++r) {
      if (skip[r]) continue;
      const std::size_t row = c.rows - errors.size() + r + 1;
      if (!errors[r].empty()) {
        std::fprintf(stderr, "%sik6r batch: row %zu: %s\n", progress.lineStart(), row, errors[r].c_str());
        std::fputs("error,,,,,,\n", out.get());
        ++c.bad;
        continue;
      }
      const Nearest<double>& n = best[k++];
      if (n.status != Status::ok) ++c.unsolved;
      csvRow(out.get(), n);
    }
    progress.update(c.rows);
  }
  progress.finish();
  if (const Result<> closed = closeCsvOutput(std::move(out), a.output); !closed) return closed.failure();
  std::fprintf(stderr, "ik6r batch: %zu rows, %zu bad, %zu without an exact solution\n", c.rows, c.bad, c.unsolved);
  return c.bad ? kExitUsage : 0;
}

// ---- .npy in ------------------------------------------------------------------------------

template <class S>
Result<int> runNpy(const ArmDescription& d, const Options<double>& opt_double, const BatchArgs& a, BatchPool& pool, NpyReader& in) {
  const NpyHeader& h = in.header();
  const std::size_t n = in.rows();
  const std::size_t cols = h.shape[1] * h.shape[2];  // 12 or 16
  const BasicArm<S> arm = d.arm.template cast<S>();
  Options<S> opt;
  opt.variant = opt_double.variant;
  opt.check_limits = opt_double.check_limits;
  std::optional<NpyReader> seed_in;
  if (a.seeds) {
    Result<NpyReader> opened = NpyReader::open(*a.seeds);
    if (!opened) return opened.failure();
    seed_in.emplace(std::move(*opened));
    const NpyHeader& sh = seed_in->header();
    if (sh.shape.size() != 2 || sh.shape[1] != 6 || sh.shape[0] != n || sh.descr != h.descr)
      return usageError(*a.seeds + ": expected seeds of shape (" + std::to_string(n) + ", 6) and dtype " + h.descr +
                        ", got " + sh.shapeText() + " " + sh.descr);
  }
  const bool npy_out = a.output && endsWith(*a.output, ".npy");
  if (a.all && !npy_out) return usageError("--all: needs an .npy output (N x 8 x 6 joints and N x 8 status)");
  std::optional<NpyWriter> q_out, status_out;
  CsvOutput csv;
  if (npy_out) {
    Result<NpyWriter> q_file =
        NpyWriter::create(*a.output, h.descr, a.all ? std::vector<std::size_t>{n, 8, 6} : std::vector<std::size_t>{n, 6});
    if (!q_file) return q_file.failure();
    q_out.emplace(std::move(*q_file));
    Result<NpyWriter> status_file =
        NpyWriter::create(statusPath(a), "|u1", a.all ? std::vector<std::size_t>{n, 8} : std::vector<std::size_t>{n});
    if (!status_file) return status_file.failure();
    status_out.emplace(std::move(*status_file));
  } else {
    Result<CsvOutput> opened = openCsvOutput(a.output);
    if (!opened) return opened.failure();
    csv = std::move(*opened);
    std::fputs("status,q1,q2,q3,q4,q5,q6\n", csv.get());
  }
  const std::size_t chunk = a.chunk;
  std::vector<S> rows(chunk * cols), seed_rows(seed_in ? chunk * 6 : 0);
  std::vector<Pose<S>> poses(chunk);
  std::vector<Joints<S>> seeds(seed_in ? chunk : 0);
  std::vector<S> q(chunk * (a.all ? 48 : 6));
  std::vector<Status> status(chunk * (a.all ? 8 : 1));
  std::vector<Nearest<S>> best(a.all ? 0 : chunk);
  std::vector<bool> refused(chunk);
  const S nan = std::numeric_limits<S>::quiet_NaN();
  Counts c;
  Progress progress("ik6r batch", n);
  for (std::size_t done = 0; done < n;) {
    const std::size_t m = n - done < chunk ? n - done : chunk;
    if (const Result<> read = in.read(rows.data(), m); !read) return read.failure();
    if (seed_in) {
      if (const Result<> read = seed_in->read(seed_rows.data(), m); !read) return read.failure();
      for (std::size_t i = 0; i < m; ++i)
        for (std::size_t j = 0; j < 6; ++j) seeds[i][j] = seed_rows[6 * i + j];
    }
    for (std::size_t i = 0; i < m; ++i) {
      const S* r = &rows[cols * i];
      Pose<S>& p = poses[i];
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) p.R.m[k][j] = r[4 * k + j];
      p.p = {r[3], r[7], r[11]};
      // A 4 x 4 row's last line must be 0 0 0 1; a double rotation the server's check (the
      // CSV form's); a float one the float solver's own.
      bool bad = cols == 16 && !(r[12] == S(0) && r[13] == S(0) && r[14] == S(0) && r[15] == S(1));
      if constexpr (std::is_same_v<S, double>) bad = bad || !server::checkRotation(p.R).ok();
      refused[i] = bad;
    }
    const Joints<S>* seed_ptr = seed_in ? seeds.data() : nullptr;
    if (a.all) {
      inverseBatch(pool, arm, poses.data(), seed_ptr, m, SlotArrays<S>{q.data(), status.data()}, opt);
    } else {
      nearestBatch(pool, arm, poses.data(), seed_ptr, m, best.data(), opt);
      for (std::size_t i = 0; i < m; ++i) {
        status[i] = best[i].status;
        for (std::size_t j = 0; j < 6; ++j) q[6 * i + j] = best[i].index >= 0 ? best[i].solution.q[j] : nan;
      }
    }
    const std::size_t slots = a.all ? 8 : 1;
    for (std::size_t i = 0; i < m; ++i) {
      if (refused[i])
        for (std::size_t k = 0; k < slots; ++k) {
          status[slots * i + k] = Status::invalid_pose;
          for (std::size_t j = 0; j < 6; ++j) q[(slots * i + k) * 6 + j] = nan;
        }
      bool exact = false, invalid = false;
      for (std::size_t k = 0; k < slots; ++k) {
        exact = exact || status[slots * i + k] == Status::ok;
        invalid = invalid || status[slots * i + k] == Status::invalid_pose || status[slots * i + k] == Status::invalid_seed;
      }
      if (invalid) {
        ++c.bad;
        if (c.bad <= 10)
          std::fprintf(stderr, "%sik6r batch: row %zu: %s\n", progress.lineStart(), done + i + 1,
                       refused[i] ? "not a rigid transform" : to_string(status[slots * i]));
      }
      if (!exact) ++c.unsolved;
    }
    if (npy_out) {
      if (const Result<> written = q_out->write(q.data(), m); !written) return written.failure();
      static_assert(sizeof(Status) == 1, "status is written as uint8");
      if (const Result<> written = status_out->write(status.data(), m); !written) return written.failure();
    } else {
      for (std::size_t i = 0; i < m; ++i) {
        if (refused[i]) {
          std::fputs("error,,,,,,\n", csv.get());
          continue;
        }
        csvRow(csv.get(), best[i]);
      }
    }
    done += m;
    c.rows = done;
    progress.update(done);
  }
  progress.finish();
  if (npy_out) {
    if (const Result<> closed = q_out->close(); !closed) return closed.failure();
    if (const Result<> closed = status_out->close(); !closed) return closed.failure();
  } else if (const Result<> closed = closeCsvOutput(std::move(csv), a.output); !closed) {
    return closed.failure();
  }
  std::fprintf(stderr, "ik6r batch: %zu rows, %zu bad, %zu without an exact solution\n", c.rows, c.bad, c.unsolved);
  return c.bad ? kExitUsage : 0;
}

}  // namespace

Result<int> runBatchWith(const ArmDescription& d, const Options<double>& opt, const BatchArgs& a) {
  if (a.chunk == 0) return usageError("--chunk: must be at least 1");
  BatchPool pool(a.threads);
  if (!endsWith(a.input, ".npy")) return runCsv(d, opt, a, pool);
  // An input or seed file that cannot be read is bad input (exit code 2, npy.hpp); an output
  // that cannot be written an I/O failure (exit code 1).
  Result<NpyReader> in = NpyReader::open(a.input);
  if (!in) return in.failure();
  const NpyHeader& h = in->header();
  if (h.shape.size() != 3 || (h.shape[1] != 3 && h.shape[1] != 4) || h.shape[2] != 4)
    return usageError(a.input + ": expected poses of shape (N, 3, 4) or (N, 4, 4), got " + h.shapeText());
  if (h.descr == "<f8") return runNpy<double>(d, opt, a, pool, *in);
  if (h.descr == "<f4") return runNpy<float>(d, opt, a, pool, *in);
  return usageError(a.input + ": dtype " + h.descr + " is not supported (float64 '<f8' or float32 '<f4')");
}

}  // namespace ik6r::cli
