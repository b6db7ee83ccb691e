#include "physics/landing_judge.h"

#include <algorithm>
#include <cmath>

namespace perch::physics {

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kInFlight: return "in_flight";
    case Outcome::kLanded: return "landed";
    case Outcome::kCrashed: return "crashed";
    case Outcome::kSlidOff: return "slid_off";
    case Outcome::kTippedOver: return "tipped_over";
    case Outcome::kOutOfBounds: return "out_of_bounds";
    case Outcome::kTimeout: return "timeout";
  }
  return "unknown";
}

void LandingJudge::reset(const LandingJudgeParams& params, const PlateFrame& plate,
                         const Eigen::Vector2d& plate_half_size_m, const Eigen::Vector3d& p_start_W, int n_feet,
                         double time_limit_s) {
  params_ = params;
  plate_ = plate;
  plate_half_size_m_ = plate_half_size_m;
  p_start_W_ = p_start_W;
  all_feet_mask_ = n_feet >= 32 ? 0xffffffffu : ((1u << n_feet) - 1u);
  time_limit_s_ = time_limit_s;
  rest_since_s_ = -1.0;
  foot_on_plate_time_s_.fill(-1e9);
  report_ = JudgeReport{};
}

double LandingJudge::tilt_error_rad(const RigidBodyState& s) const {
  const double c = std::clamp(s.z_B_W().dot(plate_.normal_W()), -1.0, 1.0);
  return std::acos(c);
}

Outcome LandingJudge::decide(Outcome outcome, double time_s, const char* detail) {
  report_.outcome = outcome;
  report_.end_time_s = time_s;
  report_.detail = detail;
  return outcome;
}

Outcome LandingJudge::update(const JudgeStepInput& in) {
  if (report_.outcome != Outcome::kInFlight) return report_.outcome;
  const RigidBodyState& after = *in.state_after;
  const ContactSummary& c = in.contacts;

  if ((after.p_WB_W - p_start_W_).norm() > params_.out_of_bounds_m) {
    return decide(Outcome::kOutOfBounds, in.time_s, "farther than out_of_bounds_m from the start");
  }

  if (!report_.touched_down) {
    if (c.any()) {
      // First contact: record the touchdown metrics from the state before this step's contact.
      const RigidBodyState& before = *in.state_before;
      report_.touchdown_time_s = in.time_s;
      report_.touchdown_speed_mps = before.v_WB_W.norm();
      report_.touchdown_normal_speed_mps = -before.v_WB_W.dot(plate_.normal_W());
      report_.tilt_error_rad = tilt_error_rad(before);
      report_.touchdown_p_PB_P = plate_.R_WP.transpose() * (before.p_WB_W - plate_.p_WP_W);
      if (c.frame_on_plate || c.frame_on_other) {
        return decide(Outcome::kCrashed, in.time_s, "first contact by the frame, not the feet");
      }
      if (c.feet_on_other_mask != 0) {
        return decide(Outcome::kCrashed, in.time_s, "first contact with the ground, pole or housing");
      }
      if (report_.touchdown_speed_mps > params_.max_touchdown_speed_mps) {
        return decide(Outcome::kCrashed, in.time_s, "touchdown faster than max_touchdown_speed_mps");
      }
      if (report_.tilt_error_rad > params_.max_touchdown_tilt_rad) {
        return decide(Outcome::kCrashed, in.time_s, "touchdown more tilted than max_touchdown_tilt_rad");
      }
      report_.touched_down = true;
    }
  } else {
    // After a feet-first touchdown: slid off the plate's area, tipped, hit something, or at rest.
    const Eigen::Vector3d p_PB_P = plate_.R_WP.transpose() * (after.p_WB_W - plate_.p_WP_W);
    if (std::abs(p_PB_P.x()) > plate_half_size_m_.x() || std::abs(p_PB_P.y()) > plate_half_size_m_.y()) {
      return decide(Outcome::kSlidOff, in.time_s, "centre of mass left the plate's area after touchdown");
    }
    if (c.frame_on_plate || tilt_error_rad(after) > params_.tipped_over_tilt_rad) {
      return decide(Outcome::kTippedOver, in.time_s, "tilted past tipped_over_tilt_rad on the plate");
    }
    if (c.frame_on_other || c.feet_on_other_mask != 0) {
      return decide(Outcome::kCrashed, in.time_s, "hit the ground, pole or housing after touchdown");
    }
    // Feet on the plate, with the hold window bridging one-step contact flicker.
    bool all_feet_on_plate = true;
    for (int i = 0; i < 32 && ((all_feet_mask_ >> i) & 1u) != 0; ++i) {
      if ((c.feet_on_plate_mask >> i) & 1u) foot_on_plate_time_s_[static_cast<size_t>(i)] = in.time_s;
      all_feet_on_plate &=
          in.time_s - foot_on_plate_time_s_[static_cast<size_t>(i)] <= params_.foot_contact_hold_s + 1e-9;
    }
    const bool at_rest = after.v_WB_W.norm() < params_.rest_speed_mps &&
                         after.w_WB_B.norm() < params_.rest_rate_radps && all_feet_on_plate && in.rotors_at_idle;
    if (!at_rest) {
      rest_since_s_ = -1.0;
    } else {
      if (rest_since_s_ < 0.0) rest_since_s_ = in.time_s;
      if (in.time_s - rest_since_s_ >= params_.rest_hold_s - 1e-9) {
        report_.time_to_rest_s = rest_since_s_ - report_.touchdown_time_s;
        return decide(Outcome::kLanded, in.time_s, "feet-first touchdown, then at rest on the plate");
      }
    }
  }

  if (in.time_s >= time_limit_s_ - 1e-9) {
    return decide(Outcome::kTimeout, in.time_s, "time limit reached");
  }
  return Outcome::kInFlight;
}

}  // namespace perch::physics
