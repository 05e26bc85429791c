#pragma once
// What every ik6r subcommand shares: its argument reader, the number and option readers, the
// common options (--arm, --variant, --no-limits). Each returns a Result (result.hpp): a usage
// or input error is a Failure with exit code 2, its message the stderr line.
#include <cctype>
#include <optional>
#include <string>
#include <vector>

#include "ik6r/arm_description.hpp"
#include "ik6r/inverse.hpp"
#include "result.hpp"

namespace ik6r::cli {

// Minimal flag reader: flags with a fixed count of values, plus positionals. A flag read is
// taken out, so what is left after every flag is read are the positionals.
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
  // The `count` values after `name`; none when `name` is not given.
  Result<std::optional<std::vector<std::string>>> values(const std::string& name, std::size_t count) {
    for (std::size_t i = 0; i < args_.size(); ++i) {
      if (args_[i] != name) continue;
      if (i + count >= args_.size()) return usageError(name + " needs " + std::to_string(count) + " value(s)");
      std::vector<std::string> v(args_.begin() + static_cast<std::ptrdiff_t>(i + 1),
                                 args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      args_.erase(args_.begin() + static_cast<std::ptrdiff_t>(i), args_.begin() + static_cast<std::ptrdiff_t>(i + 1 + count));
      return std::optional<std::vector<std::string>>(std::move(v));
    }
    return std::optional<std::vector<std::string>>();
  }
  Result<std::optional<std::string>> value(const std::string& name) {
    auto v = values(name, 1);
    if (!v) return v.failure();
    if (!*v) return std::optional<std::string>();
    return std::optional<std::string>((**v)[0]);
  }
  // Whatever is left must be positionals (no unknown flags).
  Result<std::vector<std::string>> positionals() const {
    for (const auto& a : args_)
      if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))
        return usageError("unknown option '" + a + "'");
    return args_;
  }
  // Nothing may be left: no unknown flag, no positional.
  Result<> noneLeft() const {
    const auto p = positionals();
    if (!p) return p.failure();
    if (!p->empty()) return usageError("unexpected argument '" + p->front() + "'");
    return Done{};
  }

 private:
  std::vector<std::string> args_;
};

Result<double> parseNumber(const std::string& text, const std::string& what);
Result<std::vector<double>> parseNumbers(const std::vector<std::string>& v, const std::string& what);
// The value of `name` as a whole number in [lo, hi]; none when `name` is not given. Out of
// range, the message is "<name>: <range>".
Result<std::optional<double>> integerValue(Args& args, const std::string& name, double lo, double hi, const char* range);
// --threads N: 0..1024, 0 for every core; none when not given.
Result<std::optional<unsigned>> threadCount(Args& args);
Result<Variant> parseVariant(const std::string& s);
// --arm A (a preset, an arm JSON or a .urdf; --base and --tip pick the URDF's chain), or
// --from-urdf F, the same as --arm for a file that is a URDF whatever its name.
Result<ArmDescription> loadArm(Args& args);
Result<Options<double>> loadOptions(Args& args);

}  // namespace ik6r::cli
