#pragma once
// `ik6r remote ik|fk|state|move|estop --url URL [--token T]`: the REST API of a running
// ik6r-server from shell scripts (cpp-httplib, used as a client only).

// argv[0] is "remote". Exit codes as the rest of the CLI: 0 ok, 1 failure (HTTP error,
// refused, unreachable server), 2 bad usage or input, 3 no exact IK solution.
int runRemote(int argc, char** argv);
