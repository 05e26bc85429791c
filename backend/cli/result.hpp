#pragma once
// The CLI's one result shape. A step that can fail returns Result<T>: its value, or the Failure
// that ends the command: an exit code and the one line main prints on stderr
// after "ik6r <command>: ". Steps compose by early return:
//   const Result<double> x = parseNumber(text, "--voxel");
//   if (!x) return x.failure();
// A command returns Result<int>, the exit code it ran to (0, 3 without an exact IK solution, 2
// when batch rows were bad, each reported on its own line as it went) or its Failure. Nothing
// on the CLI's own paths throws; a library's exception is caught where the CLI calls it to
// read a file (the arm and URDF loaders) and becomes a Failure there.
#include <string>
#include <utility>
#include <variant>

namespace ik6r::cli {

// The process exit codes of every subcommand (the usage text in main.cpp lists them).
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;    // a runtime failure (I/O, a server that refused or did not answer)
constexpr int kExitUsage = 2;      // bad usage or input
constexpr int kExitNoSolution = 3; // no exact IK solution

struct Failure {
  int exit_code = kExitFailure;
  std::string message;  // without the "ik6r <command>: " prefix or a newline
};

// Bad usage or input: exit code 2.
inline Failure usageError(std::string message) { return Failure{kExitUsage, std::move(message)}; }
// A runtime failure (a file that cannot be opened or written, a server that does not answer):
// exit code 1.
inline Failure runFailure(std::string message) { return Failure{kExitFailure, std::move(message)}; }

// The value of a step that has none but can fail.
struct Done {};

template <class T = Done>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit, for `return value;`
  Result(Failure f) : v_(std::in_place_index<1>, std::move(f)) {}  // NOLINT: implicit, for `return failure;`
  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }
  // Only on an ok() result.
  T& operator*() { return *std::get_if<0>(&v_); }
  const T& operator*() const { return *std::get_if<0>(&v_); }
  T* operator->() { return std::get_if<0>(&v_); }
  const T* operator->() const { return std::get_if<0>(&v_); }
  // Only on a result that is not ok().
  const Failure& failure() const { return *std::get_if<1>(&v_); }

 private:
  std::variant<T, Failure> v_;
};

}  // namespace ik6r::cli
