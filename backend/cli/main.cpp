// ik6r: the command-line tool. Solver commands work offline; `remote` talks to a server.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.hpp"
#ifdef IK6R_HAVE_REMOTE
#include "remote.hpp"
#endif

namespace {

namespace cli = ik6r::cli;

constexpr const char* kUsage =
    "usage: ik6r <command> [options]\n"
    "\n"
    "commands:\n"
    "  fk q1 q2 q3 q4 q5 q6            flange pose for joint values (rad; --deg for degrees)\n"
    "  ik --position X Y Z (--quaternion X Y Z W | --rpy R P Y | --matrix R11 .. R33)\n"
    "     [--seed q1 .. q6]            all 8 IK slots and the nearest to the seed\n"
    "  batch --input F.csv [--output G.csv]\n"
    "                                  one pose per row (r11 r12 r13 px r21 r22 r23 py r31 r32 r33 pz\n"
    "                                  [+ 6 seed joints]) -> status,q1..q6 of the nearest solution\n"
    "  batch --input P.npy [--seeds S.npy] --output Q.npy [--status T.npy] [--all]\n"
    "        [--threads N] [--chunk N] poses N x 3 x 4 or N x 4 x 4 (float64, or float32: solved in\n"
    "                                  float) -> the nearest (N x 6) or --all 8 slots (N x 8 x 6), and\n"
    "                                  their status (uint8, ik6r::Status) in T.npy or Q.status.npy\n"
    "  paper-table [--samples N] [--seed S] [--double-only] [--strict-paper] [--floor]\n"
    "                                  the paper's protocol: Tables 3 and 4 for every variant\n"
    "                                  (--floor: the same poses solved in a wider type)\n"
    "  reachability --output M.npy [--voxel 0.05] [--orientations 200] [--threads N] [--no-limits]\n"
    "                                  for each voxel of the workspace box: x, y, z, the fraction of\n"
    "                                  a fixed uniform set of orientations with an exact solution\n"
    "                                  within the limits, the best manipulability (N x 5 float32)\n"
    "  arm [--to-urdf]                 print the arm description as JSON (or as a URDF)\n"
    "  arm --from-urdf F.urdf [--base LINK] [--tip LINK] [--to-urdf]\n"
    "                                  read an arm from a URDF (checked against the arm class and\n"
    "                                  verified by FK); print it as JSON (or as a URDF)\n"
    "  remote ik|fk|state|move|estop --url URL [--token T]\n"
    "                                  call a running ik6r-server\n"
    "\n"
    "common options: --arm FILE|preset (paper, kuka-kr6-r700, abb-irb2400; FILE: arm JSON or\n"
    "  .urdf, with --base/--tip to pick the URDF's chain), --json,\n"
    "  --variant implicit-1|implicit-2|implicit-3|explicit-1|explicit-2|explicit-3\n"
    "exit codes: 0 ok, 1 failure, 2 bad usage or input, 3 no exact IK solution\n";

#ifndef IK6R_HAVE_REMOTE
cli::Result<int> noRemote(int, char**) { return cli::runFailure("this build has no HTTP client (cpp-httplib was not found)"); }
#endif

struct Command {
  const char* name;
  cli::Result<int> (*run)(int argc, char** argv);
};

constexpr Command kCommands[] = {
    {"fk", cli::runFk},
    {"ik", cli::runIk},
    {"batch", cli::runBatch},
    {"paper-table", cli::runPaperTable},
    {"arm", cli::runArm},
    {"reachability", cli::runReachability},
#ifdef IK6R_HAVE_REMOTE
    {"remote", cli::runRemote},
#else
    {"remote", noRemote},
#endif
};

// Runs a command to its exit code; its Failure, if any, is the one line on stderr.
int run(const Command& c, int argc, char** argv) {
  try {
    const cli::Result<int> r = c.run(argc, argv);
    if (r) return *r;
    std::fprintf(stderr, "ik6r %s: %s\n", c.name, r.failure().message.c_str());
    return r.failure().exit_code;
  } catch (const std::exception& e) {
    // Not an error path: every error a command can meet is a Failure it returns. This is the
    // last resort for what the standard library or a dependency throws beyond those (memory
    // that runs out, a worker thread that cannot start, nlohmann's dump of text that is not
    // UTF-8), so that it still ends as one line and exit code 1, not an abort.
    std::fprintf(stderr, "ik6r %s: %s\n", c.name, e.what());
    return cli::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? cli::kExitUsage : cli::kExitOk;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::puts("ik6r 0.1.0");
    return 0;
  }
  const std::string cmd = argv[1];
  for (const Command& c : kCommands)
    if (cmd == c.name) return run(c, argc - 1, argv + 1);
  std::fprintf(stderr, "ik6r: unknown command '%s' (try ik6r --help)\n", cmd.c_str());
  return cli::kExitUsage;
}
