#pragma once
// `ik6r remote ik|fk|state|move|estop --url URL [--token T]`: the REST API of a running
// ik6r-server from shell scripts (cpp-httplib, used as a client only).
#include "result.hpp"

namespace ik6r::cli {

// argv[0] is "remote". Exit codes as the rest of the CLI: 0 ok, 1 failure (HTTP error,
// refused, unreachable server), 2 bad usage or input, 3 no exact IK solution.
Result<int> runRemote(int argc, char** argv);

}  // namespace ik6r::cli
