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
#include <type_traits>
#include <vector>

#include "commands.hpp"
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

int runCsv(const ArmDescription& d, const Options<double>& opt, const BatchArgs& a, BatchPool& pool) {
  if (a.all) throw BatchInputError("--all: needs an .npy output (N x 8 x 6 joints and N x 8 status)");
  if (a.seeds) throw BatchInputError("--seeds: only with an .npy input (a CSV row carries its own seed)");
  std::ifstream fin;
  std::istream* in = &std::cin;
  if (a.input != "-") {
    fin.open(a.input);
    if (!fin) throw std::runtime_error("cannot open input '" + a.input + "'");
    in = &fin;
  }
  std::FILE* out = stdout;
  if (a.output && *a.output != "-") {
    out = std::fopen(a.output->c_str(), "w");
    if (!out) throw std::runtime_error("cannot open output '" + *a.output + "'");
  }
  std::fputs("status,q1,q2,q3,q4,q5,q6\n", out);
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
        std::fputs("error,,,,,,\n", out);
        ++c.bad;
        continue;
      }
      const Nearest<double>& n = best[k++];
      if (n.status != Status::ok) ++c.unsolved;
      csvRow(out, n);
    }
    progress.update(c.rows);
  }
  progress.finish();
  if (out != stdout && std::fclose(out) != 0) throw std::runtime_error("cannot write output '" + *a.output + "'");
  std::fprintf(stderr, "ik6r batch: %zu rows, %zu bad, %zu without an exact solution\n", c.rows, c.bad, c.unsolved);
  return c.bad ? kExitUsage : 0;
}

// ---- .npy in ------------------------------------------------------------------------------

template <class S>
int runNpy(const ArmDescription& d, const Options<double>& opt_double, const BatchArgs& a, BatchPool& pool, NpyReader& in) {
  const NpyHeader& h = in.header();
  const std::size_t n = in.rows();
  const std::size_t cols = h.shape[1] * h.shape[2];  // 12 or 16
  const BasicArm<S> arm = d.arm.template cast<S>();
  Options<S> opt;
  opt.variant = opt_double.variant;
  opt.check_limits = opt_double.check_limits;
  std::unique_ptr<NpyReader> seed_in;
  if (a.seeds) {
    seed_in = std::make_unique<NpyReader>(*a.seeds);
    const NpyHeader& sh = seed_in->header();
    if (sh.shape.size() != 2 || sh.shape[1] != 6 || sh.shape[0] != n || sh.descr != h.descr)
      throw BatchInputError(*a.seeds + ": expected seeds of shape (" + std::to_string(n) + ", 6) and dtype " + h.descr +
                            ", got " + sh.shapeText() + " " + sh.descr);
  }
  const bool npy_out = a.output && endsWith(*a.output, ".npy");
  if (a.all && !npy_out) throw BatchInputError("--all: needs an .npy output (N x 8 x 6 joints and N x 8 status)");
  std::unique_ptr<NpyWriter> q_out, status_out;
  std::FILE* csv = nullptr;
  if (npy_out) {
    q_out = std::make_unique<NpyWriter>(*a.output, h.descr, a.all ? std::vector<std::size_t>{n, 8, 6} : std::vector<std::size_t>{n, 6});
    status_out = std::make_unique<NpyWriter>(statusPath(a), "|u1", a.all ? std::vector<std::size_t>{n, 8} : std::vector<std::size_t>{n});
  } else {
    csv = a.output && *a.output != "-" ? std::fopen(a.output->c_str(), "w") : stdout;
    if (!csv) throw std::runtime_error("cannot open output '" + *a.output + "'");
    std::fputs("status,q1,q2,q3,q4,q5,q6\n", csv);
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
    in.read(rows.data(), m);
    if (seed_in) {
      seed_in->read(seed_rows.data(), m);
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
      q_out->write(q.data(), m);
      static_assert(sizeof(Status) == 1, "status is written as uint8");
      status_out->write(status.data(), m);
    } else {
      for (std::size_t i = 0; i < m; ++i) {
        if (refused[i]) {
          std::fputs("error,,,,,,\n", csv);
          continue;
        }
        csvRow(csv, best[i]);
      }
    }
    done += m;
    c.rows = done;
    progress.update(done);
  }
  progress.finish();
  if (npy_out) {
    q_out->close();
    status_out->close();
  } else if (csv != stdout && std::fclose(csv) != 0) {
    throw std::runtime_error("cannot write output '" + *a.output + "'");
  }
  std::fprintf(stderr, "ik6r batch: %zu rows, %zu bad, %zu without an exact solution\n", c.rows, c.bad, c.unsolved);
  return c.bad ? kExitUsage : 0;
}

}  // namespace

int runBatchWith(const ArmDescription& d, const Options<double>& opt, const BatchArgs& a) {
  if (a.chunk == 0) throw BatchInputError("--chunk: must be at least 1");
  BatchPool pool(a.threads);
  if (!endsWith(a.input, ".npy")) return runCsv(d, opt, a, pool);
  std::unique_ptr<NpyReader> in;
  try {
    in = std::make_unique<NpyReader>(a.input);
  } catch (const std::runtime_error& e) {
    throw BatchInputError(e.what());
  }
  const NpyHeader& h = in->header();
  if (h.shape.size() != 3 || (h.shape[1] != 3 && h.shape[1] != 4) || h.shape[2] != 4)
    throw BatchInputError(a.input + ": expected poses of shape (N, 3, 4) or (N, 4, 4), got " + h.shapeText());
  try {
    if (h.descr == "<f8") return runNpy<double>(d, opt, a, pool, *in);
    if (h.descr == "<f4") return runNpy<float>(d, opt, a, pool, *in);
  } catch (const BatchInputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    // A short or unreadable input is bad input; output failures stay I/O failures.
    const std::string what = e.what();
    if (what.rfind(a.input + ":", 0) == 0 || (a.seeds && what.rfind(*a.seeds + ":", 0) == 0)) throw BatchInputError(what);
    throw;
  }
  throw BatchInputError(a.input + ": dtype " + h.descr + " is not supported (float64 '<f8' or float32 '<f4')");
}

}  // namespace ik6r::cli
