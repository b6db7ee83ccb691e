#include "physics/bullet_world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <btBulletDynamicsCommon.h>

#include "physics/rotor_model.h"

namespace perch::physics {
namespace {

btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform bt(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(Eigen::Vector3d(X.translation())));
}

// Collision margins: Bullet's default 4 cm would round off a 2 cm plate and the Crazyflie's frame;
// a margin of at most 2 mm (and at most a fifth of the smallest half size) keeps shapes true.
double margin_for(const Eigen::Vector3d& half_extents) { return std::min(0.002, 0.2 * half_extents.minCoeff()); }

// Static shapes with padded AABBs (see bullet_world.h).
template <class Shape>
class PaddedAabb : public Shape {
 public:
  using Shape::Shape;
  void getAabb(const btTransform& X, btVector3& aabb_min, btVector3& aabb_max) const override {
    Shape::getAabb(X, aabb_min, aabb_max);
    const btVector3 pad(kStaticAabbPad_m, kStaticAabbPad_m, kStaticAabbPad_m);
    aabb_min -= pad;
    aabb_max += pad;
  }
};

// Which scene part a collision object is (btCollisionObject user index); the drone is −1.
constexpr int kDroneIndex = -1;

}  // namespace

BulletWorld::BulletWorld(const Airframe& airframe, const SceneParams& scene) : scene_(scene) {
  validate_airframe(airframe, airframe.name);
  validate_scene(scene);
  foot_count_ = static_cast<int>(airframe.feet.size());
  if (foot_count_ > 31) throw std::invalid_argument("airframe " + airframe.name + ": at most 31 feet are supported");

  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                     collision_config_.get());
  world_->setGravity(btVector3(0, 0, -kGravityMps2));  // eq. 1.3

  // Static scene, one collision object per primitive (user index = role).
  const std::vector<ScenePrimitive> prims = scene_primitives(scene_);
  auto add_static = [&](std::unique_ptr<btCollisionObject>& obj, btCollisionShape* shape, const btTransform& X,
                        ScenePrimitive::Role role, double friction, double restitution) {
    obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setWorldTransform(X);
    obj->setFriction(friction);
    obj->setRestitution(restitution);
    obj->setUserIndex(static_cast<int>(role));
    world_->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                               btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  };
  const ScenePrimitive& g = prims[static_cast<int>(ScenePrimitive::Role::kGround)];
  ground_shape_ = std::make_unique<PaddedAabb<btBoxShape>>(btVector3(g.half_extents_m.x(), g.half_extents_m.y(), 0.5));
  ground_shape_->setMargin(0.002);
  add_static(ground_, ground_shape_.get(), btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.5)), g.role,
             scene_.ground_friction, scene_.ground_restitution);

  const ScenePrimitive& pole = prims[static_cast<int>(ScenePrimitive::Role::kPole)];
  pole_shape_ = std::make_unique<PaddedAabb<btCylinderShapeZ>>(bt(pole.half_extents_m));
  pole_shape_->setMargin(margin_for(pole.half_extents_m));
  add_static(pole_, pole_shape_.get(), bt(pole.X_WS), pole.role, scene_.structure_friction,
             scene_.structure_restitution);

  const ScenePrimitive& housing = prims[static_cast<int>(ScenePrimitive::Role::kHousing)];
  housing_shape_ = std::make_unique<PaddedAabb<btBoxShape>>(bt(housing.half_extents_m));
  housing_shape_->setMargin(margin_for(housing.half_extents_m));
  add_static(housing_, housing_shape_.get(), bt(housing.X_WS), housing.role, scene_.structure_friction,
             scene_.structure_restitution);

  const ScenePrimitive& plate = prims[static_cast<int>(ScenePrimitive::Role::kPlate)];
  plate_shape_ = std::make_unique<PaddedAabb<btBoxShape>>(bt(plate.half_extents_m));
  plate_shape_->setMargin(margin_for(plate.half_extents_m));
  add_static(plate_, plate_shape_.get(), bt(plate.X_WS), plate.role, scene_.plate_friction, scene_.plate_restitution);

  // The drone: child 0 is the frame box, child 1 + i is foot i (the judge relies on this order).
  drone_shape_ = std::make_unique<btCompoundShape>(true, 1 + foot_count_);
  frame_shape_ = std::make_unique<btBoxShape>(bt(airframe.body_half_extents_m));
  frame_shape_->setMargin(margin_for(airframe.body_half_extents_m));
  drone_shape_->addChildShape(btTransform::getIdentity(), frame_shape_.get());
  for (const FootSpec& foot : airframe.feet) {
    foot_shapes_.push_back(std::make_unique<btSphereShape>(foot.radius_m));
    drone_shape_->addChildShape(btTransform(btQuaternion::getIdentity(), bt(foot.p_BF_B)), foot_shapes_.back().get());
  }
  btRigidBody::btRigidBodyConstructionInfo info(airframe.mass_kg, nullptr, drone_shape_.get(),
                                                bt(airframe.inertia_diag_kgm2));
  info.m_friction = airframe.contact_friction;
  info.m_restitution = airframe.contact_restitution;
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  drone_ = std::make_unique<btRigidBody>(info);
  drone_->setActivationState(DISABLE_DEACTIVATION);
  // Bullet would add its own (implicit) gyroscopic term by default; the twin applies eq. 1.13's
  // −ω × Iω explicitly, so Bullet's is switched off to count it once.
  drone_->setFlags(0);
  drone_->setUserIndex(kDroneIndex);
  world_->addRigidBody(drone_.get());
  set_mass_properties(airframe.mass_kg, airframe.inertia_diag_kgm2);
}

BulletWorld::~BulletWorld() {
  world_->removeRigidBody(drone_.get());
  for (btCollisionObject* obj : {ground_.get(), pole_.get(), housing_.get(), plate_.get()}) {
    world_->removeCollisionObject(obj);
  }
}

void BulletWorld::set_mass_properties(double mass_kg, const Eigen::Vector3d& inertia_diag_kgm2) {
  drone_->setMassProps(mass_kg, bt(inertia_diag_kgm2));
  drone_->updateInertiaTensor();
  // setMassProps leaves the cached weight m g stale; setGravity recomputes it.
  drone_->setGravity(world_->getGravity());
}

void BulletWorld::set_drone_friction(double friction) {
  if (!(friction >= 0.0) || !std::isfinite(friction)) {
    throw std::invalid_argument("bullet world: drone friction must be finite and >= 0, got " +
                                std::to_string(friction));
  }
  drone_->setFriction(friction);
}

void BulletWorld::set_drone_state(const RigidBodyState& s) {
  // Remove and re-add the body: drops its broadphase pairs, manifolds and warm-start impulses.
  world_->removeRigidBody(drone_.get());
  const Eigen::Quaterniond q = s.q_WB.normalized();
  const btTransform X(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(s.p_WB_W));
  drone_->setWorldTransform(X);
  drone_->setInterpolationWorldTransform(X);
  drone_->setLinearVelocity(bt(s.v_WB_W));
  drone_->setAngularVelocity(bt(q * s.w_WB_B));
  drone_->setInterpolationLinearVelocity(bt(s.v_WB_W));
  drone_->setInterpolationAngularVelocity(bt(q * s.w_WB_B));
  drone_->clearForces();
  drone_->updateInertiaTensor();
  world_->addRigidBody(drone_.get());
  drone_->setGravity(world_->getGravity());
  solver_->reset();
}

void BulletWorld::read_drone_state(RigidBodyState& out) const {
  const btTransform& X = drone_->getWorldTransform();
  const btQuaternion q = X.getRotation();
  out.p_WB_W = eig(X.getOrigin());
  out.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  out.v_WB_W = eig(drone_->getLinearVelocity());
  out.w_WB_B = out.q_WB.conjugate() * eig(drone_->getAngularVelocity());
}

void BulletWorld::apply_wrench_W(const Eigen::Vector3d& f_W, const Eigen::Vector3d& tau_W) {
  drone_->applyCentralForce(bt(f_W));
  drone_->applyTorque(bt(tau_W));
}

void BulletWorld::step(double dt_s) { world_->stepSimulation(dt_s, 0); }

void BulletWorld::set_plate_angle(double plate_angle_rad) {
  SceneParams next = scene_;
  next.plate_angle_rad = plate_angle_rad;
  validate_scene(next);
  scene_ = next;
  plate_->setWorldTransform(bt(plate_box_pose(scene_)));
  // Cached contacts with the plate are stale now; the AABB must follow the new pose.
  world_->getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(plate_->getBroadphaseHandle(),
                                                                          dispatcher_.get());
  world_->updateSingleAabb(plate_.get());
}

ContactSummary BulletWorld::contacts(double contact_distance_m) const {
  ContactSummary out;
  const int n = dispatcher_->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher_->getInternalManifoldPointer()[i];
    const btCollisionObject* a = m->getBody0();
    const btCollisionObject* b = m->getBody1();
    const bool drone_is_a = a == drone_.get();
    if (!drone_is_a && b != drone_.get()) continue;
    const auto role = static_cast<ScenePrimitive::Role>((drone_is_a ? b : a)->getUserIndex());
    for (int j = 0; j < m->getNumContacts(); ++j) {
      const btManifoldPoint& pt = m->getContactPoint(j);
      if (pt.getDistance() > contact_distance_m) continue;
      // The compound's child index: 0 = frame, 1 + i = foot i.
      const int child = drone_is_a ? pt.m_index0 : pt.m_index1;
      const bool on_plate = role == ScenePrimitive::Role::kPlate;
      if (child <= 0) {
        (on_plate ? out.frame_on_plate : out.frame_on_other) = true;
      } else {
        (on_plate ? out.feet_on_plate_mask : out.feet_on_other_mask) |= 1u << (child - 1);
      }
      out.touches_ground |= role == ScenePrimitive::Role::kGround;
      out.touches_pole |= role == ScenePrimitive::Role::kPole;
      out.touches_housing |= role == ScenePrimitive::Role::kHousing;
    }
  }
  return out;
}

}  // namespace perch::physics
