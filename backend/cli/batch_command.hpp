#pragma once
// `ik6r batch` on the batch API (ik6r/batch.hpp, ik6r/batch_pool.hpp): CSV as before, and NumPy
// .npy in and out, streamed in chunks (constant memory for any size), solved on a thread pool.
//   in:  CSV rows (r11 r12 r13 px r21 .. pz [+ 6 seed joints]), or .npy N x 3 x 4 / N x 4 x 4
//        float64 or float32 (a float32 file is solved in float), seeds from --seeds (N x 6)
//   out: nearest (default): CSV status,q1..q6, or .npy N x 6 joints + N status;
//        --all: .npy N x 8 x 6 joints + N x 8 status (slot order of ik6r/inverse.hpp).
//        The status file is --status F.npy, or the output's name with .status.npy; its values
//        are ik6r::Status (0 ok, 1 approximate, 2 joint_limit, 3 unreachable, 4 singular,
//        5 invalid_pose, 6 invalid_seed), uint8.
// A progress bar goes to stderr for a run over a second, and only when stderr is a terminal.
#include <cstddef>
#include <optional>
#include <string>

#include "ik6r/arm_description.hpp"
#include "ik6r/inverse.hpp"
#include "result.hpp"

namespace ik6r::cli {

struct BatchArgs {
  std::string input;                  // path, or "-" for CSV on stdin
  std::optional<std::string> output;  // path, or "-" / none for CSV on stdout
  std::optional<std::string> seeds;   // .npy N x 6
  std::optional<std::string> status;  // .npy status output
  bool all = false;                   // all 8 slots (.npy output only)
  unsigned threads = 0;               // 0: every core
  std::size_t chunk = 65536;          // poses a chunk
};

// Runs the command; returns the exit code (0, or 2 when some rows were bad: each one a line on
// stderr), or the Failure of bad usage or input (exit code 2) or of an I/O failure (1).
Result<int> runBatchWith(const ArmDescription& arm, const Options<double>& options, const BatchArgs& args);

}  // namespace ik6r::cli
