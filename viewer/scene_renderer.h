#pragma once
// Off-screen OpenGL rendering of the landing scene with OSMesa (software GL: no display, no GPU).
// Legacy fixed-function GL (Mesa's compatibility profile): directional lighting with colour
// materials, multisampled framebuffer object resolved by a blit into the OSMesa buffer.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "physics/airframe.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"
#include "viewer/camera.h"
#include "viewer/image.h"

namespace perch::viewer {

struct RendererParams {
  int width_px = 640;   ///< image width, pixels, in [16, 8192]
  int height_px = 480;  ///< image height, pixels, in [16, 8192]
  /// Samples per pixel of the multisampled framebuffer: 0 renders straight into the OSMesa buffer
  /// (no antialiasing); 2–16 asks for MSAA, clamped to what the GL reports (llvmpipe: 4).
  int msaa_samples = 4;
};

/// What one frame shows. Everything in W, SI units.
struct RenderScene {
  std::vector<physics::ScenePrimitive> primitives;  ///< ground, pole, housing, plate
  physics::Airframe airframe;                       ///< drone geometry: body box, rotors, feet
  physics::RigidBodyState drone;                    ///< true pose of the drone
  std::optional<Eigen::Isometry3d> goal_X_WB;       ///< goal pose, drawn as a translucent ghost
  std::vector<Eigen::Vector3d> trail_W;             ///< past body positions, oldest first
};

/// Colours the renderer gives each part (before lighting), exposed so tests can classify pixels.
struct Palette {
  static constexpr Rgb kSky{209, 219, 230};
  static constexpr Rgb kGround{140, 150, 128};
  static constexpr Rgb kGrid{105, 114, 96};
  static constexpr Rgb kPole{128, 128, 140};
  static constexpr Rgb kHousing{64, 69, 77};
  static constexpr Rgb kPlate{235, 140, 38};
  static constexpr Rgb kBody{26, 64, 204};
  static constexpr Rgb kArm{90, 90, 95};
  static constexpr Rgb kRotorPositiveYaw{230, 38, 38};   ///< rotor with yaw_sign = +1
  static constexpr Rgb kRotorNegativeYaw{235, 215, 30};  ///< rotor with yaw_sign = −1
  static constexpr Rgb kFoot{20, 20, 20};
  static constexpr Rgb kGhost{240, 250, 255};  ///< drawn with alpha kGhostAlpha
  static constexpr double kGhostAlpha = 0.35;
  static constexpr Rgb kTrail{200, 30, 160};
};

/// An OSMesa context with its colour buffer and (when MSAA is on) a multisampled FBO.
/// Not thread-safe; each render() makes this context current on the calling thread.
class SceneRenderer {
 public:
  /// Throws std::invalid_argument for a bad size and std::runtime_error when OSMesa or the FBO
  /// cannot be created.
  explicit SceneRenderer(const RendererParams& params = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Renders one frame. Throws std::invalid_argument for an invalid camera.
  [[nodiscard]] Image render(const RenderScene& scene, const Camera& camera);
  /// Clears and reads back only (the benchmark's baseline: the fixed cost of a frame).
  [[nodiscard]] Image clear_only();

  [[nodiscard]] int width() const { return params_.width_px; }
  [[nodiscard]] int height() const { return params_.height_px; }
  /// MSAA samples actually in use (0 when off).
  [[nodiscard]] int msaa_samples() const { return samples_; }
  /// The GL_RENDERER string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  [[nodiscard]] const std::string& gl_renderer() const { return gl_renderer_; }

 private:
  struct Gl;
  void make_current();
  void begin_frame();
  Image end_frame();

  RendererParams params_;
  int samples_ = 0;
  std::string gl_renderer_;
  std::unique_ptr<Gl> gl_;
};

/// Goal pose from a goal position and body z axis (eq. 6.1's g): the rotation is the smallest one
/// taking +z to `z_axis_W`, so the ghost has zero yaw.
[[nodiscard]] Eigen::Isometry3d goal_pose(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_axis_W);

}  // namespace perch::viewer
