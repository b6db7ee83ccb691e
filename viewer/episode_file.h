#pragma once
// The episode file: one flown episode as the training, evaluation and demo code record it and the
// viewer replays it. JSON (nlohmann_json), one object; the full layout with units is in
// docs/viewer.md ("Episode file"). Loading validates every field and names the bad one, e.g.
// "episode run/ep3.json: steps[12].q: expected an array of 4 numbers".

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "physics/rigid_body_state.h"
#include "physics/scene.h"

namespace perch::viewer {

/// One recorded physics step.
struct EpisodeStep {
  double time_s = 0.0;                    ///< simulated time since the episode start, s, non-decreasing
  physics::RigidBodyState state;          ///< body state at time_s (W/B frames of design.md §2)
  std::vector<double> rotor_speed_radps;  ///< rotor speeds, rad/s, one per rotor (may be empty)
  bool in_contact = false;                ///< the drone touched anything this step
};

/// The goal g = [p, ṗ, z axis, ω] of eq. 6.1 (training/landing_goal.h has the same layout).
struct EpisodeGoal {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< goal body position, m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< goal velocity, m/s
  Eigen::Vector3d z_W = Eigen::Vector3d::UnitZ();  ///< goal body z axis in W, unit
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();   ///< goal angular velocity in B, rad/s
};

/// The landing judge's verdict (physics/landing_judge.h JudgeReport); −1 marks "not reached".
struct EpisodeOutcome {
  /// One of: in_flight, landed, crashed, slid_off, tipped_over, out_of_bounds, timeout.
  std::string result = "in_flight";
  double touchdown_time_s = -1.0;     ///< time of the first contact, s
  double touchdown_speed_mps = -1.0;  ///< |v| just before the first contact, m/s
  double tilt_error_rad = -1.0;       ///< angle(z_B, plate normal) at the first contact, rad
  double time_to_rest_s = -1.0;       ///< touchdown → at rest, s (landed only)
};

struct EpisodeRecord {
  std::string airframe = "x500";  ///< airframe name, loadable by physics::load_airframe_by_name
  physics::SceneParams scene;     ///< the scene the episode was flown in
  EpisodeGoal goal;
  std::vector<EpisodeStep> steps;  ///< at least one step, oldest first
  EpisodeOutcome outcome;
};

/// Serializes to the JSON text of docs/viewer.md.
[[nodiscard]] std::string episode_to_json(const EpisodeRecord& episode);
/// Parses and validates; `source` names the file in error messages. Throws std::runtime_error
/// naming the source, the field path and what was wrong.
[[nodiscard]] EpisodeRecord episode_from_json(std::string_view text, const std::string& source = "<string>");

/// Writes the episode file. Throws std::runtime_error naming the path if it cannot be written.
void save_episode(const EpisodeRecord& episode, const std::filesystem::path& file);
/// Reads and validates an episode file. Throws std::runtime_error naming the path and field.
[[nodiscard]] EpisodeRecord load_episode(const std::filesystem::path& file);

/// Index of the touchdown step: the first step at or after outcome.touchdown_time_s when that is
/// recorded, else the first step in contact; empty when the drone never touched anything.
[[nodiscard]] std::optional<std::size_t> touchdown_step(const EpisodeRecord& episode);
/// Index of the last step with time_s ≤ t_s (0 for t_s before the start).
[[nodiscard]] std::size_t step_at_time(const EpisodeRecord& episode, double t_s);

}  // namespace perch::viewer
