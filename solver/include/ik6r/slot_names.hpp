#pragma once
// The words for a slot's branch and flags, as every interface spells them (REST, WebSocket,
// the CLI, the examples, the OpenAPI document): one owner, next to the slot layout
// (inverse.hpp) they name.
#include <cstdint>

#include "ik6r/inverse.hpp"

namespace ik6r {

enum class BranchPart : std::uint8_t { shoulder, elbow, wrist };

// "front"/"back", "up"/"down", "noflip"/"flip" for slot `index` (0..7).
constexpr const char* branchName(int index, BranchPart part) noexcept {
  switch (part) {
    case BranchPart::shoulder: return slotShoulder(index) ? "back" : "front";
    case BranchPart::elbow: return slotElbow(index) ? "down" : "up";
    case BranchPart::wrist: return slotWrist(index) ? "flip" : "noflip";
  }
  return "";
}

// Both words of a part, bit 0 first (the OpenAPI enum).
constexpr const char* branchWord(BranchPart part, int bit) noexcept { return branchName(bit == 0 ? 0 : 7, part); }

struct SlotFlagName {
  SlotFlag flag;
  const char* name;
};
// Every SlotFlag in bit order, with its name.
inline constexpr SlotFlagName kSlotFlagNames[] = {
    {kNearShoulderSingularity, "near_shoulder_singularity"},
    {kNearElbowSingularity, "near_elbow_singularity"},
    {kNearWristSingularity, "near_wrist_singularity"},
    {kShoulderSingular, "shoulder_singular"},
    {kElbowSingular, "elbow_singular"},
    {kWristSingular, "wrist_singular"},
    {kApproximate, "approximate"},
    {kOutsideFoldLimit, "outside_fold_limit"},
};

constexpr const char* to_string(SlotFlag f) noexcept {
  for (const SlotFlagName& n : kSlotFlagNames)
    if (n.flag == f) return n.name;
  return "unknown";
}

}  // namespace ik6r
