#pragma once
// A helper process the server owns (the mock board): started with a pipe on its stdout, its
// first line read with a deadline, terminated when this object goes (and when the server dies:
// PR_SET_PDEATHSIG), so no test or demo leaves one behind.
#include <chrono>
#include <string>
#include <vector>

#include <sys/types.h>

namespace ik6r::server {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Starts argv[0] (a path) and waits for its first stdout line. Throws std::runtime_error with
  // the reason (not found, exited, no line before the deadline). Later output goes to stderr.
  static ChildProcess start(const std::vector<std::string>& argv, std::chrono::milliseconds deadline,
                            std::string& first_line);

  pid_t pid() const noexcept { return pid_; }
  bool running() const noexcept;
  // SIGTERM, then SIGKILL after `grace`.
  void terminate(std::chrono::milliseconds grace = std::chrono::milliseconds(2000)) noexcept;

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
};

// A directory of this process alone (mkdtemp under $TMPDIR or /tmp, mode 0700) for the files of
// a helper it starts: the mock board's --link lives here, so no other server reopens it and no
// pty number is ever named. Removed, with whatever is left in it, when this object goes.
class PrivateDir {
 public:
  // Throws std::runtime_error with the reason.
  explicit PrivateDir(const std::string& prefix);
  ~PrivateDir();
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;

  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

// An executable named `name`: `explicit_path` if given, else the first of `candidates` that
// exists and is executable, else a search of $PATH. Empty if none.
std::string findExecutable(const std::string& name, const std::string& explicit_path,
                           const std::vector<std::string>& candidates);

}  // namespace ik6r::server
