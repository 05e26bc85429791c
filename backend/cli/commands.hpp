#pragma once
// The solver-side subcommands of the ik6r CLI. Each returns the process exit code:
//   0 success, 1 runtime failure (I/O), 2 usage or input error, 3 no exact IK solution.
// Errors are written to stderr as one line starting with "ik6r <command>: ".
namespace ik6r::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNoSolution = 3;

int runFk(int argc, char** argv);
int runIk(int argc, char** argv);
int runBatch(int argc, char** argv);
int runPaperTable(int argc, char** argv);
int runReachability(int argc, char** argv);
int runArm(int argc, char** argv);

}  // namespace ik6r::cli
