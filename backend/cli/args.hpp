#pragma once
// What every ik6r subcommand shares: its argument reader, the usage error (exit code 2, one
// line on stderr), the common options (--arm, --variant, --no-limits) and the guard that turns
// an exception into that line and an exit code.
#include <cctype>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ik6r/arm_description.hpp"
#include "ik6r/inverse.hpp"

namespace ik6r::cli {

// A usage or input error: reported as one stderr line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Minimal flag reader: flags with a fixed count of values, plus positionals.
class Args {
 public:
  Args(int argc, char** argv) : args_(argv + 1, argv + argc) {}

  bool flag(const std::string& name) {
    for (std::size_t i = 0; i < args_.size(); ++i)
      if (args_[i] == name) {
        args_.erase(args_.begin() + static_cast<std::ptrdiff_t>(i));
        return true;
      }
    return false;
  }
  std::optional<std::vector<std::string>> values(const std::string& name, std::size_t count) {
    for (std::size_t i = 0; i < args_.size(); ++i) {
      if (args_[i] != name) continue;
      if (i + count >= args_.size()) throw UsageError(name + " needs " + std::to_string(count) + " value(s)");
      std::vector<std::string> v(args_.begin() + static_cast<std::ptrdiff_t>(i + 1),
                                 args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      args_.erase(args_.begin() + static_cast<std::ptrdiff_t>(i), args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      return v;
    }
    return std::nullopt;
  }
  std::optional<std::string> value(const std::string& name) {
    auto v = values(name, 1);
    if (!v) return std::nullopt;
    return (*v)[0];
  }
  // Whatever is left must be positionals (no unknown flags).
  std::vector<std::string> positionals() const {
    for (const auto& a : args_)
      if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))
        throw UsageError("unknown option '" + a + "'");
    return args_;
  }

 private:
  std::vector<std::string> args_;
};

double parseNumber(const std::string& text, const std::string& what);
std::vector<double> parseNumbers(const std::vector<std::string>& v, const std::string& what);
Variant parseVariant(const std::string& s);
// --arm A (a preset, an arm JSON or a .urdf; --base and --tip pick the URDF's chain), or
// --from-urdf F, the same as --arm for a file that is a URDF whatever its name.
ArmDescription loadArm(Args& args);
Options<double> loadOptions(Args& args);

template <class F>
int guarded(const char* command, F&& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "ik6r %s: %s\n", command, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ik6r %s: %s\n", command, e.what());
    return kExitFailure;
  }
}


}  // namespace ik6r::cli
