#pragma once
// The subcommands of the ik6r CLI. Each returns the exit code it ran to, or the Failure that
// stopped it (result.hpp), which main prints on stderr as one line starting with
// "ik6r <command>: ".
#include "result.hpp"

namespace ik6r::cli {

Result<int> runFk(int argc, char** argv);
Result<int> runIk(int argc, char** argv);
Result<int> runBatch(int argc, char** argv);
Result<int> runPaperTable(int argc, char** argv);
Result<int> runReachability(int argc, char** argv);
Result<int> runArm(int argc, char** argv);

}  // namespace ik6r::cli
