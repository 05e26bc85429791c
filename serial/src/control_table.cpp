#include "ik6r/dxl/control_table.hpp"

#include <array>
#include <cmath>

namespace ik6r::dxl {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Current units: PRO 54 raw x 33000/2048 mA, PRO 42 raw x 8250/2048 mA (the PRO table's units).
constexpr std::array<ModelSpec, 3> kModels{{
    {"H54-100-S500-R", 53768, 250961, 33000.0 / 2048.0},
    {"H54-200-S500-R", 54024, 250961, 33000.0 / 2048.0},
    {"H42-20-S300-R", 51200, 151875, 8250.0 / 2048.0},
}};

}  // namespace

const ModelSpec* findModel(std::string_view name) noexcept {
  for (const ModelSpec& m : kModels)
    if (name == m.name) return &m;
  return nullptr;
}

const ModelSpec* findModelByNumber(std::uint16_t number) noexcept {
  for (const ModelSpec& m : kModels)
    if (number == m.number) return &m;
  return nullptr;
}

const char* supportedModelsText() noexcept {
  return "53768 (H54-100-S500-R), 54024 (H54-200-S500-R), 51200 (H42-20-S300-R)";
}

std::int32_t radiansToPulses(const ModelSpec& model, double radians) noexcept {
  if (!std::isfinite(radians)) return 0;
  const double pulses = std::round(radians * double(model.max_pulse) / kPi);
  if (pulses > double(model.max_pulse)) return model.max_pulse;
  if (pulses < -double(model.max_pulse)) return -model.max_pulse;
  return static_cast<std::int32_t>(pulses);
}

double pulsesToRadians(const ModelSpec& model, std::int32_t pulses) noexcept {
  return double(pulses) * kPi / double(model.max_pulse);
}

double velocityUnitsToRadPerSecond(const ModelSpec& model, std::int32_t raw) noexcept {
  return double(raw) * (1000.0 / 60.0) * kPi / double(model.max_pulse);
}

double currentUnitsToAmpere(const ModelSpec& model, std::int16_t raw) noexcept {
  return double(raw) * model.milliamp_per_unit / 1000.0;
}

const char* hardwareErrorBitName(int bit) noexcept {
  switch (bit) {
    case 0: return "input voltage";
    case 1: return "motor hall sensor";
    case 2: return "overheating";
    case 3: return "motor encoder";
    case 4: return "electrical shock";
    case 5: return "overload";
    default: return "unknown";
  }
}

}  // namespace ik6r::dxl

namespace ik6r::dxl {

std::string hardwareErrorText(std::uint8_t bits) {
  if (bits == 0) return "none";
  std::string text;
  for (int bit = 7; bit >= 0; --bit) {
    if (!(bits & (1u << bit))) continue;
    if (!text.empty()) text += ", ";
    text += hardwareErrorBitName(bit);
  }
  return text;
}

}  // namespace ik6r::dxl
