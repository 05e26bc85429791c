#include "args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>

#include "ik6r/inverse.hpp"
#include "ik6r/urdf/urdf_arm.hpp"

namespace ik6r::cli {

Result<double> parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    return usageError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) return usageError(what + ": '" + text + "' is not finite");
  return v;
}

Result<std::vector<double>> parseNumbers(const std::vector<std::string>& v, const std::string& what) {
  std::vector<double> r;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Result<double> x = parseNumber(v[i], what + "[" + std::to_string(i) + "]");
    if (!x) return x.failure();
    r.push_back(*x);
  }
  return r;
}

Result<std::optional<double>> integerValue(Args& args, const std::string& name, double lo, double hi, const char* range) {
  const auto text = args.value(name);
  if (!text) return text.failure();
  if (!*text) return std::optional<double>();
  const Result<double> x = parseNumber(**text, name);
  if (!x) return x.failure();
  if (*x < lo || *x > hi || *x != std::floor(*x)) return usageError(name + ": " + range);
  return std::optional<double>(*x);
}

Result<std::optional<unsigned>> threadCount(Args& args) {
  const auto x = integerValue(args, "--threads", 0, 1024, "must be an integer 0..1024 (0: every core)");
  if (!x) return x.failure();
  if (!*x) return std::optional<unsigned>();
  return std::optional<unsigned>(static_cast<unsigned>(**x));
}

Result<Variant> parseVariant(const std::string& s) {
  for (Variant v : kVariants)
    if (s == to_string(v)) return v;
  return usageError("--variant: unknown variant '" + s + "' (implicit-1..3, explicit-1..3)");
}

Result<ArmDescription> loadArm(Args& args) {
  urdf::ChainEnds ends;
  const auto base = args.value("--base");
  if (!base) return base.failure();
  const auto tip = args.value("--tip");
  if (!tip) return tip.failure();
  const auto from_urdf = args.value("--from-urdf");
  if (!from_urdf) return from_urdf.failure();
  const auto arm = args.value("--arm");
  if (!arm) return arm.failure();
  ends.base = base->value_or("");
  ends.tip = tip->value_or("");
  if (*from_urdf && *arm) return usageError("--from-urdf: give either --arm or --from-urdf");
  const bool urdf_named = *arm && (*arm)->size() > 5 && (*arm)->substr((*arm)->size() - 5) == ".urdf";
  if (!*from_urdf && (!ends.base.empty() || !ends.tip.empty()) && !urdf_named)
    return usageError("--base/--tip: only for an arm given as a URDF");
  // The file-loading edge: the arm and URDF loaders throw a standard exception naming the file
  // and the field (the configuration edge's idiom); here it becomes the command's usage error.
  // They are the only calls on a command's path that throw for bad input.
  try {
    if (*from_urdf) return urdf::loadUrdfFile(**from_urdf, ends);
    return urdf::loadArm(arm->value_or("paper"), ends);
  } catch (const std::exception& e) {
    return usageError(std::string(*from_urdf ? "--from-urdf: " : "--arm: ") + e.what());
  }
}

Result<Options<double>> loadOptions(Args& args) {
  Options<double> o;
  const auto variant = args.value("--variant");
  if (!variant) return variant.failure();
  if (*variant) {
    const Result<Variant> v = parseVariant(**variant);
    if (!v) return v.failure();
    o.variant = *v;
  }
  if (args.flag("--no-limits")) o.check_limits = false;
  return o;
}

}  // namespace ik6r::cli
