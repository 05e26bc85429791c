// The link: opening the transport, the handshake (models, bus identity, EEPROM), a loss and the
// reconnect with backoff.
#include "driver_impl.hpp"

namespace ik6r::dxl {
namespace detail {

PortStatus DxlArmDriver::open() {
  bus_.reset();
  transport_.reset();  // our own lock first: the port is opened exclusively
  PortStatus opened = config_.open_transport ? config_.open_transport(transport_)
                                             : openTransport(config_.port, config_.baud, transport_);
  if (opened.ok() && !transport_) opened = PortStatus::fail(PortCode::open_failed, "no transport opened");
  if (!opened.ok()) {
    transport_.reset();
    return opened;
  }
  bus_ = std::make_unique<Bus>(*transport_, std::chrono::microseconds(long(config_.reply_margin_s * 1e6)));
  tx_link_down_ = false;
  return {};
}

// On a reconnect: the bus must be the one start() found (a reopened device name may lead to
// another board: a reused pty number, a swapped adapter, another server's mock board).
// `with_information`: Model Information has been read too (the ping alone gives the rest).
PortStatus DxlArmDriver::checkIdentity(const BusIdentity& found, bool with_information) {
  if (!identity_) {
    if (with_information) identity_ = found;
    return {};
  }
  std::string first;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const MotorIdentity& was = (*identity_)[i];
    const MotorIdentity& now = found[i];
    std::string what;
    if (now.model_number != was.model_number)
      what = "Model Number " + std::to_string(now.model_number) + ", was " + std::to_string(was.model_number);
    else if (now.firmware != was.firmware)
      what = "Firmware Version " + std::to_string(now.firmware) + ", was " + std::to_string(was.firmware);
    else if (with_information && now.model_information != was.model_information)
      what = "Model Information " + std::to_string(now.model_information) + ", was " + std::to_string(was.model_information);
    else
      continue;
    if (changed++ == 0) first = jointName(i, joints_[i]) + ": " + what;
  }
  if (changed == 0) return {};
  return PortStatus::fail(
      PortCode::wrong_motor,
      "bus identity changed on " + transport_->describe() + ": " + first +
          (changed > 1 ? " (and " + std::to_string(changed - 1) + (changed > 2 ? " more motors)" : " more motor)") : "") +
          "; not the board this driver started on, nothing written");
}

// Pings every ID, checks the bus identity (on a reconnect) and the models, reads torque,
// hardware error and present position, and (when every motor's torque is off, so EEPROM is
// writable) sets Return Delay Time 0 and the position limits. Nothing is ever written that
// could move the arm, and nothing at all before the identity and the models are checked.
PortStatus DxlArmDriver::handshake() {
  const int attempts = 1 + std::max(config_.retries, 2);
  BusIdentity identity{};
  for (std::size_t i = 0; i < 6; ++i) {
    const JointMotor& j = joints_[i];
    Reply r;
    for (int a = 0; a < attempts && !r.ok(); ++a) {
      r = bus_->ping(j.id);
      if (r.status == TxStatus::link_down) break;
    }
    if (!r.ok())
      return PortStatus::fail(r.status == TxStatus::link_down ? PortCode::link_down : PortCode::no_answer,
                              jointName(i, j) + ": no answer to ping on " + transport_->describe() + " (" +
                                  to_string(r.status) + ")");
    identity[i].model_number = readLe16(r.data.data());
    identity[i].firmware = r.data.size() > 2 ? r.data[2] : 0;
  }
  if (PortStatus s = checkIdentity(identity, false); !s.ok()) return s;
  for (std::size_t i = 0; i < 6; ++i) {
    const JointMotor& j = joints_[i];
    const std::uint16_t number = identity[i].model_number;
    const ModelSpec* found = findModelByNumber(number);
    if (found == nullptr)
      return PortStatus::fail(PortCode::wrong_motor, jointName(i, j) + ": model number " + std::to_string(number) +
                                                         " is not a legacy Dynamixel PRO this bridge drives (supported: " +
                                                         supportedModelsText() + "; PRO(A) and PRO+ use another control table)");
    if (found != j.model)
      return PortStatus::fail(PortCode::wrong_motor, jointName(i, j) + ": found " + found->name + " (" +
                                                         std::to_string(found->number) + ") but the arm description says " +
                                                         j.model->name + " (" + std::to_string(j.model->number) + ")");
  }
  Replies info;
  bool info_ok = false;
  for (int a = 0; a < attempts && !info_ok; ++a) {
    if (bus_->syncRead(pro::kModelInformation, 4, ids_, info) == TxStatus::link_down) {
      tx_link_down_ = true;
      break;
    }
    info_ok = std::all_of(info.begin(), info.end(), [](const Reply& r) { return r.ok(); });
  }
  if (!info_ok)
    return PortStatus::fail(PortCode::bus_error, "cannot read Model Information of every motor on " + transport_->describe());
  for (std::size_t i = 0; i < 6; ++i) identity[i].model_information = readLe32(info[i].data.data());
  if (PortStatus s = checkIdentity(identity, true); !s.ok()) return s;
  bool status_ok = false;
  for (int a = 0; a < attempts && !status_ok && !tx_link_down_; ++a) status_ok = pollStatus();
  if (!status_ok) return PortStatus::fail(PortCode::bus_error, "cannot read Torque Enable / Hardware Error Status of every motor");
  bool any_torque = false;
  for (const MotorState& m : work_.motor) any_torque = any_torque || m.torque_on;
  if (!any_torque) {
    for (std::size_t i = 0; i < 6; ++i) {
      const JointMotor& j = joints_[i];
      std::vector<std::uint8_t> limits = le32(j.max_pulse);
      const std::vector<std::uint8_t> min = le32(j.min_pulse);
      limits.insert(limits.end(), min.begin(), min.end());  // Max(36) then Min(40): one write
      Reply r;
      for (int a = 0; a < attempts && !r.ok(); ++a) r = bus_->write(j.id, pro::kReturnDelayTime, {0});
      if (r.ok() && (r.error & kErrorNumberMask) == 0) {
        r = Reply{};
        for (int a = 0; a < attempts && !r.ok(); ++a) r = bus_->write(j.id, pro::kMaxPositionLimit, limits);
      }
      if (!r.ok() || (r.error & kErrorNumberMask) != 0)
        return PortStatus::fail(PortCode::bus_error, jointName(i, j) + ": cannot write Return Delay Time / position limits (" +
                                                         (r.ok() ? errorNumberName(r.error) : to_string(r.status)) + ")");
    }
  } else {
    work_.message = "torque already on at connect: EEPROM (return delay, position limits) left as it is";
  }
  std::array<bool, 6> ok{};
  bool feedback_ok = false;
  for (int a = 0; a < attempts && !feedback_ok && !tx_link_down_; ++a) feedback_ok = readFeedback(true, ok);
  if (!feedback_ok) return PortStatus::fail(PortCode::bus_error, "cannot read the present positions of every motor");
  goalFromPresent();
  return {};
}

void DxlArmDriver::onLinkDown(const std::string& why) {
  bus_.reset();
  transport_.reset();
  work_.link = LinkState::lost;
  work_.needs_rearm = true;
  work_.message = "link lost: " + why;
  resetCycleRate();
  goalFromPresent();  // the last known present: nothing is sent until re-armed anyway
  failed_cycles_ = 0;
  backoff_s_ = config_.reconnect_initial_s;
  next_reconnect_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff_s_));
  std::lock_guard<std::mutex> lock(mutex_);
  command_.reset();
  hold_requested_ = false;
}

void DxlArmDriver::tryReconnect() {
  if (Clock::now() < next_reconnect_) return;
  work_.link = LinkState::reconnecting;
  PortStatus connected = open();
  if (connected.ok()) connected = handshake();
  if (connected.ok()) {
    work_.link = LinkState::connected;
    work_.needs_rearm = true;  // the transport came back; motion does not
    work_.torque_on = std::all_of(work_.motor.begin(), work_.motor.end(), [](const MotorState& m) { return m.torque_on; });
    work_.fault = anyFault();
    ++work_.reconnects;
    if (work_.message.rfind("torque already on", 0) != 0) work_.message = "reconnected: re-arm to move";
    last_good_ = Clock::now();
    failed_cycles_ = 0;
    resetCycleRate();
    return;
  }
  bus_.reset();
  transport_.reset();
  work_.message = "reconnecting: " + connected.message;
  backoff_s_ = std::min(backoff_s_ * 2, config_.reconnect_max_s);
  next_reconnect_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(backoff_s_));
}

}  // namespace detail

}  // namespace ik6r::dxl
