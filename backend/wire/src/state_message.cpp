#include "ik6r/wire/state_message.hpp"

#include <algorithm>
#include <cmath>

namespace ik6r::server {

Json activeWarnings(const SupervisorSnapshot& s) {
  Json w = Json::array();
  if (s.estop) w.push_back(warningJson("ESTOP", "e-stop latched"));
  if (std::find(s.reasons.begin(), s.reasons.end(), "STALE_COMMAND") != s.reasons.end())
    w.push_back(warningJson("STALE_COMMAND", "no fresh target: holding"));
  if (s.has_driver && s.driver.link != motion::LinkState::connected)
    w.push_back(warningJson("LINK_LOST", std::string("serial link ") + to_string(s.driver.link) +
                                             (s.driver.message.empty() ? "" : ": " + s.driver.message.str())));
  double slowest = 1.0;
  std::string slowed;
  for (std::size_t i = 0; i < 6; ++i)
    if (s.speed_scale[i] < 1.0) {
      slowest = std::min(slowest, s.speed_scale[i]);
      slowed += (slowed.empty() ? "joint" : ", joint") + std::to_string(i + 1);
    }
  if (!slowed.empty())
    w.push_back(warningJson("SINGULARITY_SLOWDOWN", slowed + " slowed near a singularity (speed limit x" +
                                                        std::to_string(slowest).substr(0, 4) + ")", slowest));
  if (s.has_driver && s.driver.bus_saturated)
    w.push_back(warningJson("BUS_SATURATED", s.driver.bus_warning.empty() ? "the serial bus cannot carry the cycle rate asked"
                                                                          : s.driver.bus_warning.str(),
                            std::isfinite(s.driver.cycle_rate_hz) ? std::optional<double>(s.driver.cycle_rate_hz) : std::nullopt));
  if (s.deadman && !s.enabled) w.push_back(warningJson("DEADMAN_RELEASED", "dead-man enable not held: live targets are refused"));
  // The port's fault as it gives it: its code as the value, its text as the message.
  if (s.has_driver)
    for (std::size_t i = 0; i < 6; ++i)
      if (const motion::MotorFault& f = s.driver.motor[i].fault; f.active)
        w.push_back(warningJson("MOTOR_FAULT", f.text.empty() ? "fault " + std::to_string(f.code) : f.text.str(),
                                double(f.code), int(i) + 1));
  return w;
}

Json stateJson(const ArmDescription& arm, const SupervisorSnapshot& s, const StateContext& c, const std::string& client) {
  Joints<double> measured = s.commanded;
  if (s.has_driver)
    for (std::size_t i = 0; i < 6; ++i) measured[i] = s.driver.motor[i].position;
  bool finite = true;
  for (const double v : measured) finite = finite && std::isfinite(v);
  if (!finite) measured = s.commanded;  // never serialise NaN (it would become null)

  Json motors = Json::array();
  for (std::size_t i = 0; i < 6; ++i) {
    // error: the port's fault code (0: none); alert: a fault is reported; fault: its text.
    const motion::MotorFault none{};
    const motion::MotorFault& f = s.has_driver ? s.driver.motor[i].fault : none;
    motors.push_back({{"id", arm.motors[i].id},
                      {"error", f.code},
                      {"alert", f.active},
                      {"fault", f.active ? f.text.str() : std::string()},
                      {"torque", s.has_driver && s.driver.motor[i].torque_on}});
  }
  const bool controller_is_ws = s.controller && s.controller->rfind("ws-", 0) == 0;
  Json reasons = Json::array();
  for (const auto& r : s.reasons) reasons.push_back(r);
  const double quality = std::isfinite(s.driver.link_quality) ? s.driver.link_quality : 0.0;
  const double age = std::isfinite(s.driver.cycle_age_s) ? s.driver.cycle_age_s : 0.0;
  return {{"seq", c.seq},
          {"stamp", c.stamp_s},
          {"mode", to_string(s.mode)},
          {"reasons", std::move(reasons)},
          {"estop", s.estop},
          {"armed", s.armed},
          {"live", s.live},
          {"controller", s.controller ? Json(*s.controller) : Json(nullptr)},
          {"controller_name", s.controller_name.empty() ? Json(nullptr) : Json(s.controller_name)},
          {"handover", s.handover_from ? Json{{"from", *s.handover_from},
                                              {"name", s.handover_name.empty() ? Json(nullptr) : Json(s.handover_name)},
                                              {"expires_in_s", s.handover_left_s}}
                                       : Json(nullptr)},
          {"you_control", s.controller && *s.controller == client},
          {"observers", std::max(0, c.ws_clients - (controller_is_ws ? 1 : 0))},
          {"commanded", jointStateJson(arm, s.commanded)},
          {"measured", jointStateJson(arm, measured)},
          {"tcp_pose", poseJson(forward(arm.arm, measured))},
          {"target_pose", s.has_target ? poseJson(forward(arm.arm, s.target)) : Json(nullptr)},
          {"link",
           // A driver that is not running (not started yet, or stopped) has no link: "lost";
           // no driver at all (--serial none): "none".
           {{"state", !s.has_driver ? "none" : s.driver.link == motion::LinkState::stopped ? "lost" : to_string(s.driver.link)},
            {"quality", s.has_driver ? quality : 0.0},
            {"age_s", s.has_driver ? age : 0.0},
            {"message", s.has_driver ? s.driver.message.str() : std::string("no serial link (--serial none)")},
            // What the bus carries: a 57,600-baud bus cannot run 6 motors at 100 Hz (fault
            // matrix S10); the driver then runs at what the wire allows and says so.
            {"cycle_rate_hz", s.has_driver && std::isfinite(s.driver.cycle_rate_hz) ? s.driver.cycle_rate_hz : 0.0},
            {"overruns", s.has_driver ? s.driver.overruns : 0},
            {"saturated", s.has_driver && s.driver.bus_saturated}}},
          {"motors", std::move(motors)},
          {"warnings", activeWarnings(s)},
          {"measured_warnings", measuredArmWarnings(arm, measured)},
          {"deadman", {{"engaged", s.deadman}, {"held", s.enabled}}},
          {"speed_scale", s.speed_scale},
          {"counters",
           {{"refused_jumps", s.refused_jumps},
            {"stale_holds", s.stale_holds},
            {"move_timeouts", s.move_timeouts},
            {"dropped_state_frames", c.dropped_state_frames},
            {"internal_errors", c.internal_errors},
            {"driver_cycles", s.driver.cycles}}}};
}

}  // namespace ik6r::server
