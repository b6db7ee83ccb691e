#pragma once
// The Bullet world of the twin: the static scene (ground, pole, housing, inclined plate) and the
// drone's one dynamic body (a compound of the frame box and the foot spheres). Owns every Bullet
// object; the Twin drives it, and the benchmark steps it bare for its baseline.
//
// Choices for speed and determinism: one btDbvtBroadphase, static scene parts as plain collision
// objects, the ground a finite box (no infinite plane, so no ground pair while flying high),
// stepSimulation(dt, 0) (one fixed step, no sub-steps, no interpolation), no deactivation.
// The static shapes report AABBs padded by kStaticAabbPad_m: Bullet's compound algorithm drops a
// child's contact manifold whenever the child's AABB stops overlapping the other shape's, and a
// foot resting exactly on a face has AABBs that merely touch, so without the pad resting contacts
// vanish for single steps (losing warm starting and kicking a light drone). The pad changes only
// culling, never the contact geometry.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "physics/airframe.h"
#include "physics/landing_judge.h"
#include "physics/rigid_body_state.h"
#include "physics/scene.h"

class btBroadphaseInterface;
class btBoxShape;
class btCollisionDispatcher;
class btCollisionObject;
class btCollisionShape;
class btCompoundShape;
class btCylinderShapeZ;
class btDefaultCollisionConfiguration;
class btDiscreteDynamicsWorld;
class btRigidBody;
class btSequentialImpulseConstraintSolver;
class btSphereShape;

namespace perch::physics {

/// AABB pad of the static scene shapes, m (see above).
inline constexpr double kStaticAabbPad_m = 0.005;

class BulletWorld {
 public:
  /// Builds the scene and the drone's collision shape from `airframe` (geometry and contact
  /// material; mass properties are set with set_mass_properties). Validates both inputs.
  BulletWorld(const Airframe& airframe, const SceneParams& scene);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  /// Mass (kg) and principal inertia (kg m², in B) of the drone body; gravity follows the mass.
  void set_mass_properties(double mass_kg, const Eigen::Vector3d& inertia_diag_kgm2);

  /// The drone's Coulomb friction factor (Bullet multiplies it by the touched surface's), ≥ 0.
  void set_drone_friction(double friction);

  /// Places the drone at s (pose and velocities) with no forces and no cached contacts, so a
  /// reset world is indistinguishable from a fresh one (determinism).
  void set_drone_state(const RigidBodyState& s);

  /// Reads the drone's state (ω converted to B).
  void read_drone_state(RigidBodyState& out) const;

  /// Adds a force through the CoM and a torque, both in W, for the next step only.
  void apply_wrench_W(const Eigen::Vector3d& f_W, const Eigen::Vector3d& tau_W);

  /// One fixed step of dt_s (gravity, contacts, integration).
  void step(double dt_s);

  /// Moves the plate to a new incline (cheap: one transform and one AABB update).
  void set_plate_angle(double plate_angle_rad);

  /// Which drone shapes touch which scene part, from the manifolds of the last step.
  [[nodiscard]] ContactSummary contacts(double contact_distance_m) const;

  [[nodiscard]] const SceneParams& scene() const { return scene_; }
  [[nodiscard]] btDiscreteDynamicsWorld& world() { return *world_; }
  [[nodiscard]] btRigidBody& drone() { return *drone_; }
  [[nodiscard]] int foot_count() const { return foot_count_; }

 private:
  SceneParams scene_;
  int foot_count_ = 0;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;

  std::unique_ptr<btCollisionShape> ground_shape_;
  std::unique_ptr<btCollisionShape> pole_shape_;
  std::unique_ptr<btCollisionShape> housing_shape_;
  std::unique_ptr<btCollisionShape> plate_shape_;
  std::unique_ptr<btCollisionObject> ground_;
  std::unique_ptr<btCollisionObject> pole_;
  std::unique_ptr<btCollisionObject> housing_;
  std::unique_ptr<btCollisionObject> plate_;

  std::unique_ptr<btBoxShape> frame_shape_;
  std::vector<std::unique_ptr<btSphereShape>> foot_shapes_;
  std::unique_ptr<btCompoundShape> drone_shape_;
  std::unique_ptr<btRigidBody> drone_;
};

}  // namespace perch::physics
