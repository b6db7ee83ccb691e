#include "viewer/episode_view.h"

#include <cstdio>
#include <stdexcept>

namespace perch::viewer {

Camera frame_episode(const EpisodeRecord& e, double aspect) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(e.steps.size() + 6);
  for (const EpisodeStep& st : e.steps) points.push_back(st.state.p_WB_W);
  const physics::PlateFrame plate = physics::plate_frame(e.scene);
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      points.push_back(plate.p_WP_W + plate.R_WP * Eigen::Vector3d(sx * e.scene.plate_half_size_m.x(),
                                                                   sy * e.scene.plate_half_size_m.y(), 0.0));
    }
  }
  points.push_back(e.goal.p_W);
  // Keep the top of the pole's housing in view too, so the camera reads as "on a pole".
  points.push_back(plate.p_WP_W - Eigen::Vector3d(0, 0, 0.3));
  return frame_points(points, aspect);
}

EpisodeView::EpisodeView(const EpisodeRecord& episode, const physics::Airframe& airframe, const RendererParams& params,
                         const CameraOverride& over)
    : episode_(episode), renderer_(params), touchdown_(touchdown_step(episode)) {
  if (episode.steps.empty()) throw std::invalid_argument("episode view: the episode has no steps");
  camera_ = frame_episode(episode, static_cast<double>(params.width_px) / params.height_px);
  if (over.eye_W) camera_.eye_W = *over.eye_W;
  if (over.target_W) camera_.target_W = *over.target_W;
  if (over.fov_y_rad) camera_.fov_y_rad = *over.fov_y_rad;
  if (over.eye_W || over.target_W) {
    const double d = (camera_.eye_W - camera_.target_W).norm();
    camera_.near_m = std::max(0.01, 0.02 * d);
    camera_.far_m = std::max(200.0, 10.0 * d);
  }
  validate(camera_);
  scene_.primitives = physics::scene_primitives(episode.scene);
  scene_.airframe = airframe;
  scene_.goal_X_WB = goal_pose(episode.goal.p_W, episode.goal.z_W);
  scene_.trail_W.reserve(episode.steps.size());
}

Image EpisodeView::render_step(std::size_t k) {
  if (k >= episode_.steps.size()) {
    throw std::out_of_range("episode view: step " + std::to_string(k) + " past the last step " +
                            std::to_string(episode_.steps.size() - 1));
  }
  scene_.drone = episode_.steps[k].state;
  scene_.trail_W.clear();
  for (std::size_t i = 0; i <= k; ++i) scene_.trail_W.push_back(episode_.steps[i].state.p_WB_W);
  return renderer_.render(scene_, camera_);
}

std::string EpisodeView::label(std::size_t k) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "t = %.2f s", episode_.steps.at(k).time_s);
  std::string s = buf;
  if (touchdown_ && *touchdown_ == k) s += " touchdown";
  if (k + 1 == episode_.steps.size()) s += " " + episode_.outcome.result;
  return s;
}

}  // namespace perch::viewer
