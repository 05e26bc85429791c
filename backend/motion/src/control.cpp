// Who steers: control ownership, display names, and the handover between clients.
#include "ik6r/motion/supervisor.hpp"

#include <algorithm>
#include <cmath>

#include "helpers.hpp"

namespace ik6r::server {
using namespace motion_detail;

bool Supervisor::requestControl(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (shut_down_) return false;
  if (controller_ && *controller_ != client) return false;
  controller_ = client;
  return true;
}

void Supervisor::releaseControl(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (!controller_ || *controller_ != client) return;
  controller_.reset();
  if (armed_) {
    holdLocked(nullptr, "");
    disarm_reason_ = "CONTROL_RELEASED";
  }
  if (handover_from_) handOverLocked(*handover_from_, "released by the holder");  // the asker is next
}

void Supervisor::clientGone(const std::string& client) {
  std::lock_guard lock(mutex_);
  names_.erase(client);
  if (handover_from_ && *handover_from_ == client) handover_from_.reset();
  if (!controller_ || *controller_ != client) return;
  controller_.reset();
  if (armed_) {
    holdLocked("CONTROLLER_GONE", "the controlling client left: holding, disarmed");
    disarm_reason_ = "CONTROLLER_GONE";
  }
}

void Supervisor::nameClient(const std::string& client, std::string name) {
  std::lock_guard lock(mutex_);
  if (names_.size() > 1024 && names_.find(client) == names_.end()) return;  // bounded: REST names are free-form
  names_[client] = std::move(name);
}

std::string Supervisor::nameOf(const std::string& client) const {
  std::lock_guard lock(mutex_);
  const auto it = names_.find(client);
  return it == names_.end() ? std::string() : it->second;
}

std::string Supervisor::whoLocked(const std::string& client) const {
  const auto name = names_.find(client);
  return name == names_.end() || name->second.empty() ? client : name->second;
}

void Supervisor::handOverLocked(const std::string& to, const char* why) {
  const std::string from = controller_ ? whoLocked(*controller_) : std::string("nobody");
  if (armed_) {
    holdLocked(nullptr, "");
    disarm_reason_ = "HANDED_OVER";
  }
  controller_ = to;
  handover_from_.reset();
  emitLocked("CONTROL_HANDED_OVER", "control passed from " + from + " to " + whoLocked(to) + ": " + why);
}

void Supervisor::expireHandoverLocked(Clock::time_point now) {
  if (!handover_from_ || now - handover_at_ < std::chrono::duration<double>(config_.handover_timeout_s)) return;
  if (!controller_ || !armed_) return handOverLocked(*handover_from_, "the holder did not answer and was disarmed");
  emitLocked("HANDOVER_EXPIRED", whoLocked(*handover_from_) + " asked for control; " + whoLocked(*controller_) +
                                     " is armed, did not answer and keeps control");
  handover_from_.reset();
}

Verdict Supervisor::requestHandover(const std::string& requester, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  if (shut_down_) return {Refusal::no_link, "server is shutting down"};
  if (!controller_) {
    controller_ = requester;
    return {};
  }
  if (*controller_ == requester) return {};
  if (handover_from_ && *handover_from_ != requester)
    return {Refusal::not_controller, "another handover request (" + whoLocked(*handover_from_) + ") is pending"};
  if (!handover_from_) emitLocked("HANDOVER_REQUESTED", whoLocked(requester) + " asks " + whoLocked(*controller_) + " for control");
  handover_from_ = requester;
  handover_at_ = now;
  return {Refusal::not_controller, "asked " + whoLocked(*controller_) + " to hand over control (decided within " +
                                       std::to_string(static_cast<int>(config_.handover_timeout_s)) + " s)"};
}

Verdict Supervisor::answerHandover(const std::string& holder, bool accept) {
  std::lock_guard lock(mutex_);
  if (!controller_ || *controller_ != holder) return {Refusal::not_controller, "only the holder answers a handover request"};
  if (!handover_from_) return {Refusal::not_controller, "no handover request is pending"};
  if (accept) {
    handOverLocked(*handover_from_, "accepted by the holder");
  } else {
    emitLocked("HANDOVER_DECLINED", whoLocked(holder) + " keeps control (" + whoLocked(*handover_from_) + " asked)");
    handover_from_.reset();
  }
  return {};
}

std::optional<std::string> Supervisor::controller() const {
  std::lock_guard lock(mutex_);
  return controller_;
}

Verdict Supervisor::holderOpLocked(const std::string& client) const {
  if (shut_down_) return {Refusal::no_link, "server is shutting down"};
  if (!controller_ || *controller_ != client) return {Refusal::not_controller, "request control first"};
  return {};
}

}  // namespace ik6r::server
