#include "training/reference/lunar_lander.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <box2d/box2d.h>

namespace perch::training::reference {
namespace {

// lunar_lander.py's constants.
constexpr double kFps = 50.0;
constexpr double kScale = 30.0;
constexpr double kMainEnginePower = 13.0;
constexpr double kSideEnginePower = 0.6;
constexpr double kInitialRandom = 1000.0;
constexpr std::array<std::array<double, 2>, 6> kLanderPoly = {
    {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}}};
constexpr double kLegAway = 20.0, kLegDown = 18.0, kLegW = 2.0, kLegH = 8.0;
constexpr double kLegSpringTorque = 40.0;
constexpr double kSideEngineHeight = 14.0, kSideEngineAway = 12.0;
constexpr double kMainEngineYLocation = 4.0;
constexpr double kViewportW = 600.0, kViewportH = 400.0;
constexpr double kW = kViewportW / kScale, kH = kViewportH / kScale;
constexpr double kHelipadY = kH / 4.0;

// Ground contact of the legs and the lander's own contact (game over), as ContactDetector.
class Contacts final : public b2ContactListener {
 public:
  b2Body* lander = nullptr;
  std::array<b2Body*, 2> legs{};
  std::array<bool, 2> leg_contact{};
  bool game_over = false;

  void BeginContact(b2Contact* c) override { update(c, true); }
  void EndContact(b2Contact* c) override { update(c, false); }

 private:
  void update(b2Contact* c, bool begin) {
    const b2Body* a = c->GetFixtureA()->GetBody();
    const b2Body* b = c->GetFixtureB()->GetBody();
    if (begin && (a == lander || b == lander)) game_over = true;
    for (int i = 0; i < 2; ++i) {
      if (a == legs[i] || b == legs[i]) leg_contact[i] = begin;
    }
  }
};

void write_body(const b2Body* body, Eigen::VectorXd& f, int at) {
  f[at + 0] = body->GetPosition().x;
  f[at + 1] = body->GetPosition().y;
  f[at + 2] = body->GetAngle();
  f[at + 3] = body->GetLinearVelocity().x;
  f[at + 4] = body->GetLinearVelocity().y;
  f[at + 5] = body->GetAngularVelocity();
}

void read_body(b2Body* body, const Eigen::VectorXd& f, int at) {
  body->SetTransform(b2Vec2(static_cast<float>(f[at]), static_cast<float>(f[at + 1])), static_cast<float>(f[at + 2]));
  body->SetLinearVelocity(b2Vec2(static_cast<float>(f[at + 3]), static_cast<float>(f[at + 4])));
  body->SetAngularVelocity(static_cast<float>(f[at + 5]));
  body->SetAwake(true);
}

// The legs (i = −1, +1) of a lander at (x0, y0), each on a revolute joint whose motor is the spring.
std::array<b2Body*, 2> create_legs(b2World& w, b2Body* lander, double x0, double y0) {
  std::array<b2Body*, 2> legs{};
  for (int k = 0; k < 2; ++k) {
    const int i = k == 0 ? -1 : 1;
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position.Set(static_cast<float>(x0 - i * kLegAway / kScale), static_cast<float>(y0));
    leg_def.angle = static_cast<float>(i * 0.05);
    b2Body* leg = w.CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef leg_fixture;
    leg_fixture.shape = &box;
    leg_fixture.density = 1.0f;
    leg_fixture.restitution = 0.0f;
    leg_fixture.friction = 0.2f;
    leg_fixture.filter.categoryBits = 0x0020;
    leg_fixture.filter.maskBits = 0x001;
    leg->CreateFixture(&leg_fixture);
    b2RevoluteJointDef rjd;
    rjd.bodyA = lander;
    rjd.bodyB = leg;
    rjd.localAnchorA.Set(0.0f, 0.0f);
    rjd.localAnchorB.Set(static_cast<float>(i * kLegAway / kScale), static_cast<float>(kLegDown / kScale));
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    rjd.motorSpeed = static_cast<float>(0.3 * i);
    rjd.lowerAngle = static_cast<float>(i == -1 ? 0.9 - 0.5 : -0.9);
    rjd.upperAngle = static_cast<float>(i == -1 ? 0.9 : -0.9 + 0.5);
    w.CreateJoint(&rjd);
    legs[k] = leg;
  }
  return legs;
}

}  // namespace

struct LunarLander::World {
  explicit World(double gravity) : world(b2Vec2(0.0f, static_cast<float>(gravity))) {
    world.SetContactListener(&contacts);
  }
  b2World world;
  Contacts contacts;
  b2Body* lander = nullptr;
  std::array<b2Body*, 2> legs{};
};

LunarLander::LunarLander(LunarLanderParams params) : params_(params) {
  if (!(params.gravity > -12.0 && params.gravity < 0.0)) {
    throw std::invalid_argument("LunarLander: gravity must be in (-12, 0) m/s^2, got " +
                                std::to_string(params.gravity));
  }
  spec_.feature_dim = LunarFeatures::kDim;
  spec_.goal_dim = 0;
  spec_.obs_dim = kObsDim;
  spec_.action_dim = 2;
  spec_.goal_is_terminal = false;
  spec_.reward = [](const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) { return 0.0; };
  spec_.observe = [](const Eigen::Ref<const Eigen::VectorXd>& f, const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> obs) { obs = observation(f); };
}

LunarLander::~LunarLander() = default;

Eigen::Matrix<double, LunarLander::kObsDim, 1> LunarLander::observation(const Eigen::Ref<const Eigen::VectorXd>& f) {
  Eigen::Matrix<double, kObsDim, 1> s;
  const int l = LunarFeatures::kLander;
  s << (f[l] - kW / 2) / (kW / 2), (f[l + 1] - (kHelipadY + kLegDown / kScale)) / (kH / 2), f[l + 3] * (kW / 2) / kFps,
      f[l + 4] * (kH / 2) / kFps, f[l + 2], 20.0 * f[l + 5] / kFps, f[LunarFeatures::kContacts],
      f[LunarFeatures::kContacts + 1];
  return s;
}

double LunarLander::shaping(const Eigen::Matrix<double, kObsDim, 1>& s) {
  return -100.0 * std::hypot(s[0], s[1]) - 100.0 * std::hypot(s[2], s[3]) - 100.0 * std::abs(s[4]) + 10.0 * s[6] +
         10.0 * s[7];
}

void LunarLander::build(const Eigen::VectorXd& context) {
  if (context.size() != kChunks + 1) {
    throw std::invalid_argument("LunarLander: a start's context is the 11 terrain heights and a seed, got " +
                                std::to_string(context.size()) + " values");
  }
  world_ = std::make_unique<World>(params_.gravity);
  b2World& w = world_->world;
  // The moon: a floor edge and the smoothed terrain (friction 0.1; pybox2d's default 0.2 for the floor).
  b2BodyDef moon_def;
  b2Body* moon = w.CreateBody(&moon_def);
  b2EdgeShape floor;
  floor.SetTwoSided(b2Vec2(0.0f, 0.0f), b2Vec2(static_cast<float>(kW), 0.0f));
  b2FixtureDef floor_fixture;
  floor_fixture.shape = &floor;
  floor_fixture.friction = 0.2f;
  moon->CreateFixture(&floor_fixture);
  for (int i = 0; i + 1 < kChunks; ++i) {
    const double x1 = kW / (kChunks - 1) * i, x2 = kW / (kChunks - 1) * (i + 1);
    b2EdgeShape edge;
    edge.SetTwoSided(b2Vec2(static_cast<float>(x1), static_cast<float>(context[i])),
                     b2Vec2(static_cast<float>(x2), static_cast<float>(context[i + 1])));
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.density = 0.0f;
    fd.friction = 0.1f;
    moon->CreateFixture(&fd);
  }
  // The lander: density 5, friction 0.1, collides with the ground only.
  const double x0 = kW / 2, y0 = kH;
  b2BodyDef body_def;
  body_def.type = b2_dynamicBody;
  body_def.position.Set(static_cast<float>(x0), static_cast<float>(y0));
  b2Body* lander = w.CreateBody(&body_def);
  std::array<b2Vec2, 6> verts;
  for (std::size_t i = 0; i < verts.size(); ++i) {
    verts[i].Set(static_cast<float>(kLanderPoly[i][0] / kScale), static_cast<float>(kLanderPoly[i][1] / kScale));
  }
  b2PolygonShape hull;
  hull.Set(verts.data(), static_cast<int32>(verts.size()));
  b2FixtureDef hull_fixture;
  hull_fixture.shape = &hull;
  hull_fixture.density = 5.0f;
  hull_fixture.friction = 0.1f;
  hull_fixture.restitution = 0.0f;
  hull_fixture.filter.categoryBits = 0x0010;
  hull_fixture.filter.maskBits = 0x001;
  lander->CreateFixture(&hull_fixture);
  world_->lander = lander;
  world_->legs = create_legs(w, lander, x0, y0);
  world_->contacts.lander = lander;
  world_->contacts.legs = world_->legs;
}

EpisodeStart LunarLander::sample_start(std::mt19937_64& rng, double) {
  // The terrain: 12 heights in [0, H/2), the pad's five flat at H/4, smoothed over three.
  std::uniform_real_distribution<double> height(0.0, kH / 2);
  std::array<double, kChunks + 1> h;
  for (double& v : h) v = height(rng);
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) h[i] = kHelipadY;
  EpisodeStart start;
  start.context.resize(kChunks + 1);
  for (int i = 0; i < kChunks; ++i) {
    const int prev = i == 0 ? kChunks : i - 1;  // Python's height[-1] is the last of the 12
    start.context[i] = 0.33 * (h[prev] + h[i] + h[i + 1]);
  }
  start.context[kChunks] = static_cast<double>(rng() >> 11);  // the dispersion seed, exact in a double
  start.goal = Eigen::VectorXd(0);
  // Gymnasium's reset: build, push, one step with no action; the start is the state it returns.
  build(start.context);
  std::uniform_real_distribution<double> push(-kInitialRandom, kInitialRandom);
  const double fx = push(rng), fy = push(rng);
  world_->lander->ApplyForceToCenter(b2Vec2(static_cast<float>(fx), static_cast<float>(fy)), true);
  dispersion_rng_.seed(static_cast<std::uint64_t>(start.context[kChunks]));
  (void)step(Eigen::Vector2d::Zero());
  start.features = features();
  return start;
}

void LunarLander::reset(const EpisodeStart& start) {
  if (start.features.size() != LunarFeatures::kDim) {
    throw std::invalid_argument("LunarLander: a start needs 20 features, got " + std::to_string(start.features.size()));
  }
  build(start.context);
  read_body(world_->lander, start.features, LunarFeatures::kLander);
  read_body(world_->legs[0], start.features, LunarFeatures::kLeft);
  read_body(world_->legs[1], start.features, LunarFeatures::kRight);
  for (int i = 0; i < 2; ++i) world_->contacts.leg_contact[i] = start.features[LunarFeatures::kContacts + i] > 0.5;
  dispersion_rng_.seed(static_cast<std::uint64_t>(start.context[kChunks]));
  prev_shaping_ = shaping(observation(start.features));
  reward_ = 0.0;
}

StepStatus LunarLander::step(const Eigen::VectorXd& action) {
  if (!world_) throw std::logic_error("LunarLander::step before reset");
  const double a0 = std::clamp(action[0], -1.0, 1.0), a1 = std::clamp(action[1], -1.0, 1.0);
  b2Body* lander = world_->lander;
  const double angle = lander->GetAngle();
  const double tip[2] = {std::sin(angle), std::cos(angle)};
  const double side[2] = {-tip[1], tip[0]};
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dispersion[2] = {u(dispersion_rng_) / kScale, u(dispersion_rng_) / kScale};
  const b2Vec2 pos = lander->GetPosition();
  double m_power = 0.0;
  if (a0 > 0.0) {
    m_power = (std::clamp(a0, 0.0, 1.0) + 1.0) * 0.5;  // 50..100 %
    const double ox = tip[0] * (kMainEngineYLocation / kScale + 2 * dispersion[0]) + side[0] * dispersion[1];
    const double oy = -tip[1] * (kMainEngineYLocation / kScale + 2 * dispersion[0]) - side[1] * dispersion[1];
    const b2Vec2 at(static_cast<float>(pos.x + ox), static_cast<float>(pos.y + oy));
    lander->ApplyLinearImpulse(b2Vec2(static_cast<float>(-ox * kMainEnginePower * m_power),
                                      static_cast<float>(-oy * kMainEnginePower * m_power)),
                               at, true);
  }
  double s_power = 0.0;
  if (std::abs(a1) > 0.5) {
    const double direction = a1 > 0.0 ? 1.0 : -1.0;
    s_power = std::clamp(std::abs(a1), 0.5, 1.0);
    const double ox = tip[0] * dispersion[0] + side[0] * (3 * dispersion[1] + direction * kSideEngineAway / kScale);
    const double oy = -tip[1] * dispersion[0] - side[1] * (3 * dispersion[1] + direction * kSideEngineAway / kScale);
    const b2Vec2 at(static_cast<float>(pos.x + ox - tip[0] * 17 / kScale),
                    static_cast<float>(pos.y + oy + tip[1] * kSideEngineHeight / kScale));
    lander->ApplyLinearImpulse(b2Vec2(static_cast<float>(-ox * kSideEnginePower * s_power),
                                      static_cast<float>(-oy * kSideEnginePower * s_power)),
                               at, true);
  }
  world_->world.Step(static_cast<float>(1.0 / kFps), 6 * 30, 2 * 30);
  const Eigen::Matrix<double, kObsDim, 1> s = observation(features());
  const double shape = shaping(s);
  reward_ = shape - prev_shaping_ - 0.30 * m_power - 0.03 * s_power;
  prev_shaping_ = shape;
  bool terminated = false;
  if (world_->contacts.game_over || std::abs(s[0]) >= 1.0) {
    terminated = true;
    reward_ = -100.0;
  }
  if (!lander->IsAwake()) {
    terminated = true;
    reward_ = 100.0;
  }
  return terminated ? StepStatus::kTerminal : StepStatus::kRunning;
}

Eigen::VectorXd LunarLander::demonstrator_action() {
  const Eigen::Matrix<double, kObsDim, 1> s = observation(features());
  const double angle_targ = std::clamp(s[0] * 0.5 + s[2] * 1.0, -0.4, 0.4);  // point toward the centre
  const double hover_targ = 0.55 * std::abs(s[0]);                           // height in proportion to the offset
  double angle_todo = (angle_targ - s[4]) * 0.5 - s[5] * 1.0;
  double hover_todo = (hover_targ - s[1]) * 0.5 - s[3] * 0.5;
  if (s[6] > 0.5 || s[7] > 0.5) {  // on the legs: only slow the fall
    angle_todo = 0.0;
    hover_todo = -s[3] * 0.5;
  }
  return Eigen::Vector2d(std::clamp(hover_todo * 20 - 1, -1.0, 1.0), std::clamp(-angle_todo * 20, -1.0, 1.0));
}

Eigen::VectorXd LunarLander::features() const {
  if (!world_) throw std::logic_error("LunarLander::features before reset");
  Eigen::VectorXd f(LunarFeatures::kDim);
  write_body(world_->lander, f, LunarFeatures::kLander);
  write_body(world_->legs[0], f, LunarFeatures::kLeft);
  write_body(world_->legs[1], f, LunarFeatures::kRight);
  for (int i = 0; i < 2; ++i) f[LunarFeatures::kContacts + i] = world_->contacts.leg_contact[i] ? 1.0 : 0.0;
  return f;
}

bool LunarLander::awake() const { return world_->lander->IsAwake(); }

double LunarLander::lander_mass() const { return world_->lander->GetMass(); }

}  // namespace perch::training::reference
