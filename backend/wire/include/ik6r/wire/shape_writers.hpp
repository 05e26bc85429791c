#pragma once
// The writers of the wire's output shapes (docs/protocol.md): one function per shape, written
// once and instantiated for two sinks, so that the streamed /ik reply, the nlohmann trees of
// the other replies, the state message and the CLI cannot write a shape two ways:
//   JsonWriter      the streaming writer of the hot replies (json_writer.hpp);
//   JsonTreeWriter  the same calls building an nlohmann value (api.hpp's poseJson and kin).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "ik6r/arm_description.hpp"
#include "ik6r/inverse.hpp"
#include "ik6r/wire/json_writer.hpp"

namespace ik6r::server {

// JsonWriter's interface, building an nlohmann::json. Unlike JsonWriter it keeps a non-finite
// number (allFinite and toWire judge the finished reply) and it never sees invalid UTF-8
// as an error (toWire replaces it), which suits text a client or a port wrote.
class JsonTreeWriter {
 public:
  JsonTreeWriter& beginObject() { return open(nlohmann::json::object()); }
  JsonTreeWriter& endObject() { return close(); }
  JsonTreeWriter& beginArray() { return open(nlohmann::json::array()); }
  JsonTreeWriter& endArray() { return close(); }
  JsonTreeWriter& key(std::string_view k) {
    key_.assign(k);
    return *this;
  }
  JsonTreeWriter& value(double v) { return put(v); }
  JsonTreeWriter& value(long long v) { return put(v); }
  JsonTreeWriter& value(int v) { return put(v); }
  JsonTreeWriter& value(bool v) { return put(v); }
  JsonTreeWriter& value(std::string_view s) { return put(std::string(s)); }
  JsonTreeWriter& value(const char* s) { return put(std::string(s)); }
  JsonTreeWriter& null() { return put(nullptr); }

  nlohmann::json take() { return std::move(root_); }

 private:
  // Where the next value goes: the root, the end of the open array, or the open object's key.
  // Only the open containers are held, and a container's own address does not move when a
  // child is added to it.
  nlohmann::json& place(nlohmann::json v) {
    if (open_.empty()) return root_ = std::move(v);
    nlohmann::json& top = *open_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return top.back();
    }
    return top[key_] = std::move(v);
  }
  JsonTreeWriter& put(nlohmann::json v) {
    place(std::move(v));
    return *this;
  }
  JsonTreeWriter& open(nlohmann::json v) {
    open_.push_back(&place(std::move(v)));
    return *this;
  }
  JsonTreeWriter& close() {
    open_.pop_back();
    return *this;
  }

  nlohmann::json root_;
  std::vector<nlohmann::json*> open_;
  std::string key_;
};

// Each writer appends one value of its shape. W is JsonWriter or JsonTreeWriter (both are
// instantiated in shape_writers.cpp).
template <class W> void writePose(W& w, const Pose<double>& pose);              // geometry_msgs/Pose
template <class W> void writeRpy(W& w, const Pose<double>& pose);               // {roll, pitch, yaw}
template <class W> void writeJointState(W& w, const ArmDescription& arm, const Joints<double>& q);
template <class W> void writeBranch(W& w, int index);                            // {shoulder, elbow, wrist}
template <class W> void writeSingularity(W& w, const SingularityDistance<double>& d);
template <class W> void writeErrorCode(W& w, int val, const char* name, std::string_view message);
template <class W>
void writeWarning(W& w, std::string_view code, std::string_view message, std::optional<double> value = {},
                  std::optional<int> joint = {});
// The NEAR_*_SINGULARITY warnings of a slot's flags, each message after `prefix`; no array of
// their own (the caller's warnings array holds them).
template <class W> void writeSingularityWarnings(W& w, const Slot<double>& slot, std::string_view prefix = {});
// The /ik reply's `workspace`: {reachable, margin}, margin in m (negative outside; a margin
// that is not finite is written as 0, reachable).
template <class W> void writeWorkspace(W& w, double margin);
// One entry of the /ik reply's `solutions` (protocol.md "Solution"). A slot with a non-finite
// joint is written as unreachable with the seed's joints, so that no null reaches a client.
template <class W>
void writeSolution(W& w, const ArmDescription& arm, const Slot<double>& slot, int index, const Joints<double>& seed);

// The value one writer call builds, as an nlohmann tree: treeOf([&](auto& w) { writePose(w, p); }).
template <class F> nlohmann::json treeOf(F&& write) {
  JsonTreeWriter w;
  write(w);
  return w.take();
}

}  // namespace ik6r::server
