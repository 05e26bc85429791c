#include "args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "ik6r/inverse.hpp"
#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::cli {

double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw UsageError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) throw UsageError(what + ": '" + text + "' is not finite");
  return v;
}

std::vector<double> parseNumbers(const std::vector<std::string>& v, const std::string& what) {
  std::vector<double> r;
  for (std::size_t i = 0; i < v.size(); ++i) r.push_back(parseNumber(v[i], what + "[" + std::to_string(i) + "]"));
  return r;
}

Variant parseVariant(const std::string& s) {
  for (Variant v : kVariants)
    if (s == to_string(v)) return v;
  throw UsageError("--variant: unknown variant '" + s + "' (implicit-1..3, explicit-1..3)");
}

ArmDescription loadArm(Args& args) {
  urdf::ChainEnds ends;
  ends.base = args.value("--base").value_or("");
  ends.tip = args.value("--tip").value_or("");
  const std::optional<std::string> from_urdf = args.value("--from-urdf");
  const std::optional<std::string> arm = args.value("--arm");
  if (from_urdf && arm) throw UsageError("--from-urdf: give either --arm or --from-urdf");
  try {
    if (from_urdf) return urdf::loadUrdfFile(*from_urdf, ends);
    if ((!ends.base.empty() || !ends.tip.empty()) && !(arm && arm->size() > 5 && arm->substr(arm->size() - 5) == ".urdf"))
      throw UsageError("--base/--tip: only for an arm given as a URDF");
    return urdf::loadArm(arm.value_or("paper"), ends);
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {
    throw UsageError(std::string(from_urdf ? "--from-urdf: " : "--arm: ") + e.what());
  }
}

Options<double> loadOptions(Args& args) {
  Options<double> o;
  if (auto v = args.value("--variant")) o.variant = parseVariant(*v);
  if (args.flag("--no-limits")) o.check_limits = false;
  return o;
}

}  // namespace ik6r::cli
