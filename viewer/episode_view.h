#pragma once
// Replays a recorded episode through the renderer: the static scene from the episode's
// SceneParams, the drone at step k, the trail up to k, the goal ghost, and one camera for the whole
// episode (framed automatically on the trajectory and the plate unless overridden).

#include <cstddef>
#include <optional>
#include <string>

#include "physics/airframe.h"
#include "viewer/camera.h"
#include "viewer/episode_file.h"
#include "viewer/scene_renderer.h"

namespace perch::viewer {

/// Overrides of the automatic camera; each field left empty keeps the automatic value.
struct CameraOverride {
  std::optional<Eigen::Vector3d> eye_W;     ///< m
  std::optional<Eigen::Vector3d> target_W;  ///< m
  std::optional<double> fov_y_rad;          ///< rad, (0, π)
};

/// The camera that frames every recorded position, the plate and the goal (camera.h frame_points).
[[nodiscard]] Camera frame_episode(const EpisodeRecord& episode, double aspect);

class EpisodeView {
 public:
  /// Keeps references to `episode` and `airframe`: both must outlive the view.
  EpisodeView(const EpisodeRecord& episode, const physics::Airframe& airframe, const RendererParams& params,
              const CameraOverride& camera_override = {});

  /// Renders step `k` (throws std::out_of_range past the last step).
  [[nodiscard]] Image render_step(std::size_t k);
  /// "t = 1.24 s", with " touchdown" at the touchdown step and the outcome at the last step.
  [[nodiscard]] std::string label(std::size_t k) const;

  [[nodiscard]] const Camera& camera() const { return camera_; }
  [[nodiscard]] SceneRenderer& renderer() { return renderer_; }

 private:
  const EpisodeRecord& episode_;
  SceneRenderer renderer_;
  Camera camera_;
  RenderScene scene_;
  std::optional<std::size_t> touchdown_;
};

}  // namespace perch::viewer
