#include "twin/dds/dds_convert.h"

#include <cmath>
#include <limits>

#include <spdlog/spdlog.h>

namespace perch::twin {

namespace {

template <std::size_t N>
std::string non_finite(const char* field, const std::array<double, N>& a) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(a[i])) return std::string(field) + "[" + std::to_string(i) + "] is " + std::to_string(a[i]);
  }
  return "";
}

std::string rotors(const char* field, const std::vector<double>& w, std::size_t rotor_count) {
  if (w.size() != rotor_count) {
    return std::string(field) + " has " + std::to_string(w.size()) + " entries, the airframe has " +
           std::to_string(rotor_count) + " rotors";
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!std::isfinite(w[i])) return std::string(field) + "[" + std::to_string(i) + "] is " + std::to_string(w[i]);
  }
  return "";
}

}  // namespace

void to_msg(const physics::RigidBodyState& s, DroneStateMsg& out) {
  out.p_WB_W({s.p_WB_W.x(), s.p_WB_W.y(), s.p_WB_W.z()});
  out.q_WB({s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z()});
  out.v_WB_W({s.v_WB_W.x(), s.v_WB_W.y(), s.v_WB_W.z()});
  out.w_WB_B({s.w_WB_B.x(), s.w_WB_B.y(), s.w_WB_B.z()});
}

void to_step_msg(const DroneStateMsg& state, const Eigen::VectorXd& rotor_command, const RotorCommandMsg* cmd,
                 EpisodeStepMsg& out) {
  out.episode_id(state.episode_id());
  out.step(state.step());
  out.time_s(state.time_s());
  out.p_WB_W(state.p_WB_W());
  out.q_WB(state.q_WB());
  out.v_WB_W(state.v_WB_W());
  out.w_WB_B(state.w_WB_B());
  out.in_contact(state.in_contact());
  out.rotor_speed_cmd_radps().assign(rotor_command.data(), rotor_command.data() + rotor_command.size());
  if (cmd != nullptr) {
    out.p_des_W(cmd->p_des_W());
    out.v_des_W(cmd->v_des_W());
    out.action(cmd->action());
    out.has_action(cmd->has_action());
  } else {
    out.p_des_W({0, 0, 0});
    out.v_des_W({0, 0, 0});
    out.action({0, 0});
    out.has_action(false);
  }
}

EpisodeEventMsg end_event(std::uint64_t step_count, const std::string& outcome, const physics::JudgeReport& j) {
  EpisodeEventMsg e;
  e.step_count(step_count);
  e.outcome(outcome);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.touchdown_speed_mps(j.touchdown_speed_mps < 0 ? nan : j.touchdown_speed_mps);
  e.tilt_error_rad(j.tilt_error_rad < 0 ? nan : j.tilt_error_rad);
  e.time_to_rest_s(j.time_to_rest_s < 0 ? nan : j.time_to_rest_s);
  return e;
}

void to_msg(const training::Goal& g, LandingGoalMsg& out) {
  using G = training::GoalLayout;
  out.p_W({g[G::kPosition], g[G::kPosition + 1], g[G::kPosition + 2]});
  out.v_W({g[G::kVelocity], g[G::kVelocity + 1], g[G::kVelocity + 2]});
  out.z_axis_W({g[G::kZAxis], g[G::kZAxis + 1], g[G::kZAxis + 2]});
  out.w_B({g[G::kAngularVelocity], g[G::kAngularVelocity + 1], g[G::kAngularVelocity + 2]});
}

training::Goal goal_of(const LandingGoalMsg& m) {
  using G = training::GoalLayout;
  training::Goal g;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    g[G::kPosition + i] = m.p_W()[k];
    g[G::kVelocity + i] = m.v_W()[k];
    g[G::kZAxis + i] = m.z_axis_W()[k];
    g[G::kAngularVelocity + i] = m.w_B()[k];
  }
  return g;
}

void to_msg(const control::PositionSetpoint& sp, PositionSetpointMsg& out) {
  out.p_des_W({sp.p_des_W.x(), sp.p_des_W.y(), sp.p_des_W.z()});
  out.v_des_W({sp.v_des_W.x(), sp.v_des_W.y(), sp.v_des_W.z()});
  out.yaw_des_rad(sp.yaw_des);
}

control::PositionSetpoint setpoint(const PositionSetpointMsg& m) {
  control::PositionSetpoint sp;
  sp.p_des_W = {m.p_des_W()[0], m.p_des_W()[1], m.p_des_W()[2]};
  sp.v_des_W = {m.v_des_W()[0], m.v_des_W()[1], m.v_des_W()[2]};
  sp.yaw_des = m.yaw_des_rad();
  return sp;
}

std::string check(const DroneStateMsg& m, std::size_t rotor_count) {
  for (const std::string& r : {non_finite("p_WB_W", m.p_WB_W()), non_finite("q_WB", m.q_WB()),
                               non_finite("v_WB_W", m.v_WB_W()), non_finite("w_WB_B", m.w_WB_B())}) {
    if (!r.empty()) return r;
  }
  if (!std::isfinite(m.time_s())) return "time_s is " + std::to_string(m.time_s());
  const auto& q = m.q_WB();
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-6) return "q_WB has norm " + std::to_string(norm) + ", not 1";
  return rotors("rotor_speed_radps", m.rotor_speed_radps(), rotor_count);
}

std::string check(const RotorCommandMsg& m, std::size_t rotor_count) {
  return rotors("rotor_speed_radps", m.rotor_speed_radps(), rotor_count);
}

std::string check(const RotorCommandMsg& c, std::uint64_t episode_id, std::uint64_t lo, std::uint64_t hi,
                  std::size_t rotor_count) {
  if (c.episode_id() != episode_id) {
    return "rotor_command for episode " + std::to_string(c.episode_id()) + " while running episode " +
           std::to_string(episode_id);
  }
  if (c.step() < lo || c.step() > hi) {
    return "rotor_command for step " + std::to_string(c.step()) + ", expected " +
           (lo == hi ? std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi));
  }
  return check(c, rotor_count);
}

std::string check(const PositionSetpointMsg& m) {
  for (const std::string& r :
       {non_finite("p_des_W", m.p_des_W()), non_finite("v_des_W", m.v_des_W()), non_finite("action", m.action())}) {
    if (!r.empty()) return r;
  }
  if (!std::isfinite(m.yaw_des_rad())) return "yaw_des_rad is " + std::to_string(m.yaw_des_rad());
  return "";
}

std::string check(const LandingGoalMsg& m) {
  for (const std::string& r : {non_finite("p_W", m.p_W()), non_finite("v_W", m.v_W()),
                               non_finite("z_axis_W", m.z_axis_W()), non_finite("w_B", m.w_B())}) {
    if (!r.empty()) return r;
  }
  return "";
}

std::string check(const EpisodeStepMsg& m) {
  if (!std::isfinite(m.time_s())) return "time_s is " + std::to_string(m.time_s());
  for (const std::string& r :
       {non_finite("p_WB_W", m.p_WB_W()), non_finite("q_WB", m.q_WB()), non_finite("v_WB_W", m.v_WB_W()),
        non_finite("w_WB_B", m.w_WB_B()), non_finite("p_des_W", m.p_des_W()), non_finite("v_des_W", m.v_des_W()),
        non_finite("action", m.action())}) {
    if (!r.empty()) return r;
  }
  const std::vector<double>& w = m.rotor_speed_cmd_radps();
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!std::isfinite(w[i])) return "rotor_speed_cmd_radps[" + std::to_string(i) + "] is " + std::to_string(w[i]);
  }
  const auto& q = m.q_WB();
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-6) return "quaternion of norm " + std::to_string(norm);
  if (m.has_action()) {
    for (double a : m.action()) {
      if (!(a >= -1.0 && a <= 1.0)) return "action " + std::to_string(a) + " outside [-1, 1]";
    }
  }
  return "";
}

void RejectLog::reject(const std::string& reason) {
  ++count_;
  if (count_ <= 20 || count_ % 1000 == 0) {
    spdlog::warn("{}: rejected sample #{}: {}", who_, count_, reason);
  }
}

}  // namespace perch::twin
