#pragma once
// The legacy Dynamixel PRO control table (H54-100-S500-R, H54-200-S500-R, H42-20-S300-R share
// one layout: the ROBOTIS e-Manual's legacy PRO table) and the per-model facts the bridge needs.
// PRO(A) and PRO+ use other addresses, so their model numbers are deliberately absent.
#include <cstdint>
#include <string>
#include <string_view>

namespace ik6r::dxl {

namespace pro {
constexpr std::uint16_t kModelNumber = 0;         // 2, R
constexpr std::uint16_t kModelInformation = 2;    // 4, R (the mock keeps its session nonce here)
constexpr std::uint16_t kFirmwareVersion = 6;     // 1, R
constexpr std::uint16_t kId = 7;                  // 1
constexpr std::uint16_t kBaudRate = 8;            // 1
constexpr std::uint16_t kReturnDelayTime = 9;     // 1, unit 2 us
constexpr std::uint16_t kOperatingMode = 11;      // 1
constexpr std::uint16_t kHomingOffset = 13;       // 4
constexpr std::uint16_t kMovingThreshold = 17;    // 4
constexpr std::uint16_t kTemperatureLimit = 21;   // 1
constexpr std::uint16_t kMaxVoltageLimit = 22;    // 2
constexpr std::uint16_t kMinVoltageLimit = 24;    // 2
constexpr std::uint16_t kAccelerationLimit = 26;  // 4
constexpr std::uint16_t kTorqueLimit = 30;        // 2
constexpr std::uint16_t kVelocityLimit = 32;      // 4
constexpr std::uint16_t kMaxPositionLimit = 36;   // 4
constexpr std::uint16_t kMinPositionLimit = 40;   // 4
constexpr std::uint16_t kShutdown = 48;           // 1
constexpr std::uint16_t kEepromEnd = 562;         // EEPROM is [0, 562): writable only with torque off
constexpr std::uint16_t kTorqueEnable = 562;      // 1
constexpr std::uint16_t kLedRed = 563;            // 1 (563..565 RGB)
constexpr std::uint16_t kGoalPosition = 596;      // 4
constexpr std::uint16_t kGoalVelocity = 600;      // 4
constexpr std::uint16_t kGoalTorque = 604;        // 2
constexpr std::uint16_t kGoalAcceleration = 606;  // 4
constexpr std::uint16_t kMoving = 610;            // 1, R
constexpr std::uint16_t kPresentPosition = 611;   // 4, R
constexpr std::uint16_t kPresentVelocity = 615;   // 4, R
constexpr std::uint16_t kPresentCurrent = 621;    // 2, R
constexpr std::uint16_t kPresentInputVoltage = 623;  // 2, R
constexpr std::uint16_t kPresentTemperature = 625;   // 1, R
constexpr std::uint16_t kRegisteredInstruction = 890;  // 1, R
constexpr std::uint16_t kStatusReturnLevel = 891;      // 1
constexpr std::uint16_t kHardwareErrorStatus = 892;    // 1, R
constexpr std::uint16_t kTableSize = 893;

// The block the cycle reads: position(4) velocity(4) unused gap(2) current(2) at 611..622.
constexpr std::uint16_t kFeedbackBlock = kPresentPosition;
constexpr std::uint16_t kFeedbackBlockLength = 12;

// Hardware Error Status (address 892) / Shutdown (address 48) bits.
constexpr std::uint8_t kErrorInputVoltage = 0x01;
constexpr std::uint8_t kErrorHallSensor = 0x02;
constexpr std::uint8_t kErrorOverheating = 0x04;
constexpr std::uint8_t kErrorEncoder = 0x08;
constexpr std::uint8_t kErrorElectricalShock = 0x10;
constexpr std::uint8_t kErrorOverload = 0x20;
}  // namespace pro

struct ModelSpec {
  const char* name;            // "H54-100-S500-R"
  std::uint16_t number;        // Model Number (address 0)
  std::int32_t max_pulse;      // +-max_pulse is +-pi (the workbench convention)
  double milliamp_per_unit;    // Present Current unit
};

// nullptr when the name or number is not a legacy PRO model this bridge drives.
const ModelSpec* findModel(std::string_view name) noexcept;
const ModelSpec* findModelByNumber(std::uint16_t number) noexcept;
// "53768 (H54-100-S500-R), 54024 (H54-200-S500-R), 51200 (H42-20-S300-R)"
const char* supportedModelsText() noexcept;

// Radians of the motor shaft (output side) <-> pulses. The conversion rounds to the nearest
// pulse and clamps to the model's range, so no value outside +-max_pulse is ever produced.
std::int32_t radiansToPulses(const ModelSpec& model, double radians) noexcept;
double pulsesToRadians(const ModelSpec& model, std::int32_t pulses) noexcept;
// Raw velocity units are motor rpm before the gearbox: 1 unit = 1000/60 pulses/s on all three
// models (gear ratio x pulses per output rev cancel), i.e. (1000/60) * pi / max_pulse rad/s.
double velocityUnitsToRadPerSecond(const ModelSpec& model, std::int32_t raw) noexcept;
double currentUnitsToAmpere(const ModelSpec& model, std::int16_t raw) noexcept;

// Name of a Hardware Error Status bit (0..5), e.g. 5 -> "overload".
const char* hardwareErrorBitName(int bit) noexcept;
// All set bits in words, e.g. "overload, motor encoder"; "none" when 0.
std::string hardwareErrorText(std::uint8_t bits);

}  // namespace ik6r::dxl
