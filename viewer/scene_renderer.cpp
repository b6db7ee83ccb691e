#include "viewer/scene_renderer.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace perch::viewer {

struct SceneRenderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA, bottom row first (OSMesa's default Y-up layout)
  GLuint fbo = 0;
  GLuint colour_rb = 0;
  GLuint depth_rb = 0;
};

namespace {

void gl_colour(Rgb c, double alpha = 1.0) { glColor4d(c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha); }

void gl_multiply(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d m = X.matrix();
  glMultMatrixd(m.data());
}

// Unit cube [-1, 1]³ scaled by half extents, with outward face normals.
void draw_box(const Eigen::Vector3d& h) {
  static constexpr int kFaces[6][4] = {{1, 3, 7, 5}, {0, 4, 6, 2}, {2, 6, 7, 3},
                                       {0, 1, 5, 4}, {4, 5, 7, 6}, {0, 2, 3, 1}};
  static constexpr double kNormals[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glNormal3dv(kNormals[f]);
    for (int k = 0; k < 4; ++k) {
      const int v = kFaces[f][k];
      glVertex3d((v & 1 ? 1 : -1) * h.x(), (v & 2 ? 1 : -1) * h.y(), (v & 4 ? 1 : -1) * h.z());
    }
  }
  glEnd();
}

// Cylinder along z, radius r, from z = −half_height to +half_height, with caps.
void draw_cylinder_z(double r, double half_height, int segments = 24) {
  glBegin(GL_QUAD_STRIP);
  for (int i = 0; i <= segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    glNormal3d(std::cos(a), std::sin(a), 0.0);
    glVertex3d(r * std::cos(a), r * std::sin(a), half_height);
    glVertex3d(r * std::cos(a), r * std::sin(a), -half_height);
  }
  glEnd();
  for (const double side : {1.0, -1.0}) {
    glBegin(GL_TRIANGLE_FAN);
    glNormal3d(0, 0, side);
    glVertex3d(0, 0, side * half_height);
    for (int i = 0; i <= segments; ++i) {
      const double a = side * 2.0 * M_PI * i / segments;
      glVertex3d(r * std::cos(a), r * std::sin(a), side * half_height);
    }
    glEnd();
  }
}

// Latitude–longitude sphere.
void draw_sphere(double r, int slices = 12, int stacks = 8) {
  for (int j = 0; j < stacks; ++j) {
    const double t0 = M_PI * j / stacks - M_PI / 2, t1 = M_PI * (j + 1) / stacks - M_PI / 2;
    glBegin(GL_QUAD_STRIP);
    for (int i = 0; i <= slices; ++i) {
      const double a = 2.0 * M_PI * i / slices;
      for (const double t : {t1, t0}) {
        const Eigen::Vector3d n(std::cos(t) * std::cos(a), std::cos(t) * std::sin(a), std::sin(t));
        glNormal3dv(n.data());
        glVertex3d(r * n.x(), r * n.y(), r * n.z());
      }
    }
    glEnd();
  }
}

// A box whose x axis runs from a to b (an arm or a leg strut), with square cross-section.
void draw_strut(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double half_width, const Eigen::Vector3d& up_hint) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (length < 1e-9) return;
  const Eigen::Vector3d x = d / length;
  Eigen::Vector3d z = up_hint - up_hint.dot(x) * x;
  if (z.norm() < 1e-6) z = x.unitOrthogonal();
  z.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << x, z.cross(x), z;
  X.translation() = 0.5 * (a + b);
  glPushMatrix();
  gl_multiply(X);
  draw_box(Eigen::Vector3d(0.5 * length, half_width, half_width));
  glPopMatrix();
}

// Ground: a finite square of the plane with a metre grid (half-metre minor lines).
void draw_ground(const physics::ScenePrimitive& prim) {
  constexpr double kHalfSize = 30.0;  // m
  glPushMatrix();
  gl_multiply(prim.X_WS);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0, 1.0);
  gl_colour(Palette::kGround);
  glBegin(GL_QUADS);
  glNormal3d(0, 0, 1);
  glVertex3d(-kHalfSize, -kHalfSize, 0);
  glVertex3d(kHalfSize, -kHalfSize, 0);
  glVertex3d(kHalfSize, kHalfSize, 0);
  glVertex3d(-kHalfSize, kHalfSize, 0);
  glEnd();
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_LIGHTING);
  gl_colour(Palette::kGrid);
  glLineWidth(1.0f);
  glBegin(GL_LINES);
  for (double v = -kHalfSize; v <= kHalfSize; v += 0.5) {
    glVertex3d(v, -kHalfSize, 0);
    glVertex3d(v, kHalfSize, 0);
    glVertex3d(-kHalfSize, v, 0);
    glVertex3d(kHalfSize, v, 0);
  }
  glEnd();
  glEnable(GL_LIGHTING);
  glPopMatrix();
}

void draw_primitive(const physics::ScenePrimitive& prim) {
  using Kind = physics::ScenePrimitive::Kind;
  using Role = physics::ScenePrimitive::Role;
  if (prim.kind == Kind::kPlane) {
    draw_ground(prim);
    return;
  }
  switch (prim.role) {
    case Role::kGround: gl_colour(Palette::kGround); break;
    case Role::kPole: gl_colour(Palette::kPole); break;
    case Role::kHousing: gl_colour(Palette::kHousing); break;
    case Role::kPlate: gl_colour(Palette::kPlate); break;
  }
  glPushMatrix();
  gl_multiply(prim.X_WS);
  if (prim.kind == Kind::kBox) {
    draw_box(prim.half_extents_m);
  } else {
    draw_cylinder_z(prim.half_extents_m.x(), prim.half_extents_m.z());
  }
  glPopMatrix();
}

// The drone in body coordinates: frame box, arms to each rotor, rotor discs coloured by spin
// direction, feet with struts up to the frame. `ghost` draws everything in one translucent colour.
void draw_drone(const physics::Airframe& af, bool ghost) {
  const auto colour = [ghost](Rgb c) {
    if (ghost) {
      gl_colour(Palette::kGhost, Palette::kGhostAlpha);
    } else {
      gl_colour(c);
    }
  };
  const Eigen::Vector3d& h = af.body_half_extents_m;
  double arm_length = af.arm_length_m;
  for (const auto& r : af.rotors) arm_length = std::max(arm_length, r.p_BR_B.head<2>().norm());
  const double arm_half_width = std::max(0.004, 0.035 * arm_length);
  const double rotor_radius = af.rotor_radius_m > 0 ? af.rotor_radius_m : 0.4 * arm_length;

  colour(Palette::kBody);
  draw_box(h);
  colour(Palette::kArm);
  for (const auto& r : af.rotors) {
    draw_strut(Eigen::Vector3d(0, 0, r.p_BR_B.z()), r.p_BR_B, arm_half_width, Eigen::Vector3d::UnitZ());
  }
  for (const auto& f : af.feet) {
    const Eigen::Vector3d top(f.p_BF_B.x(), f.p_BF_B.y(), -h.z());
    draw_strut(top, f.p_BF_B, 0.5 * arm_half_width, Eigen::Vector3d::UnitX());
  }
  colour(Palette::kFoot);
  for (const auto& f : af.feet) {
    glPushMatrix();
    glTranslated(f.p_BF_B.x(), f.p_BF_B.y(), f.p_BF_B.z());
    draw_sphere(f.radius_m);
    glPopMatrix();
  }
  for (const auto& r : af.rotors) {
    colour(r.yaw_sign > 0 ? Palette::kRotorPositiveYaw : Palette::kRotorNegativeYaw);
    glPushMatrix();
    glTranslated(r.p_BR_B.x(), r.p_BR_B.y(), r.p_BR_B.z() + arm_half_width + 0.004);
    draw_cylinder_z(rotor_radius, 0.003, 32);
    glPopMatrix();
  }
}

Eigen::Isometry3d pose_of(const physics::RigidBodyState& s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = s.q_WB.normalized().toRotationMatrix();
  X.translation() = s.p_WB_W;
  return X;
}

}  // namespace

SceneRenderer::SceneRenderer(const RendererParams& params) : params_(params), gl_(std::make_unique<Gl>()) {
  const auto check_size = [](const char* name, int v) {
    if (v < 16 || v > 8192) {
      throw std::invalid_argument(std::string("renderer: ") + name + " must be in [16, 8192] px, got " +
                                  std::to_string(v));
    }
  };
  check_size("width_px", params.width_px);
  check_size("height_px", params.height_px);
  if (params.msaa_samples < 0 || params.msaa_samples == 1 || params.msaa_samples > 16) {
    throw std::invalid_argument("renderer: msaa_samples must be 0 (off) or 2–16, got " +
                                std::to_string(params.msaa_samples));
  }
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         2,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         1,
                         0};
  gl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!gl_->context) throw std::runtime_error("renderer: OSMesaCreateContextAttribs failed (is libosmesa6 installed?)");
  gl_->buffer.resize(static_cast<std::size_t>(params.width_px) * params.height_px * 4);
  make_current();
  gl_renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));

  if (params.msaa_samples > 0) {
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples_ = std::min(params.msaa_samples, static_cast<int>(max_samples));
  }
  if (samples_ >= 2) {
    glGenFramebuffers(1, &gl_->fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
    glGenRenderbuffers(1, &gl_->colour_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, gl_->colour_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, params.width_px, params.height_px);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, gl_->colour_rb);
    glGenRenderbuffers(1, &gl_->depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, gl_->depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, params.width_px,
                                     params.height_px);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, gl_->depth_rb);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("renderer: multisampled framebuffer incomplete (status 0x" +
                               [status] {
                                 char s[16];
                                 std::snprintf(s, sizeof s, "%x", status);
                                 return std::string(s);
                               }() +
                               ", " + std::to_string(samples_) + " samples)");
    }
  } else {
    samples_ = 0;
  }
}

SceneRenderer::~SceneRenderer() {
  if (gl_->context) {
    make_current();
    if (gl_->fbo) glDeleteFramebuffers(1, &gl_->fbo);
    if (gl_->colour_rb) glDeleteRenderbuffers(1, &gl_->colour_rb);
    if (gl_->depth_rb) glDeleteRenderbuffers(1, &gl_->depth_rb);
    OSMesaDestroyContext(gl_->context);
  }
}

void SceneRenderer::make_current() {
  if (!OSMesaMakeCurrent(gl_->context, gl_->buffer.data(), GL_UNSIGNED_BYTE, params_.width_px, params_.height_px)) {
    throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
  }
}

void SceneRenderer::begin_frame() {
  make_current();
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  glViewport(0, 0, params_.width_px, params_.height_px);
  glClearColor(Palette::kSky.r / 255.0f, Palette::kSky.g / 255.0f, Palette::kSky.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

Image SceneRenderer::end_frame() {
  if (gl_->fbo) {
    // MSAA resolve: blit the multisampled FBO into the OSMesa buffer (framebuffer 0).
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, params_.width_px, params_.height_px, 0, 0, params_.width_px, params_.height_px,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  glFinish();
  Image out(params_.width_px, params_.height_px);
  for (int y = 0; y < params_.height_px; ++y) {
    const std::uint8_t* src =
        gl_->buffer.data() + static_cast<std::size_t>(params_.height_px - 1 - y) * params_.width_px * 4;
    std::uint8_t* dst = out.rgb.data() + static_cast<std::size_t>(y) * params_.width_px * 3;
    for (int x = 0; x < params_.width_px; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  return out;
}

Image SceneRenderer::clear_only() {
  begin_frame();
  return end_frame();
}

Image SceneRenderer::render(const RenderScene& scene, const Camera& camera) {
  validate(camera);
  begin_frame();

  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d P = projection_matrix(camera, static_cast<double>(params_.width_px) / params_.height_px);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  const Eigen::Matrix4d V = view_matrix(camera);
  glLoadMatrixd(V.data());

  // One sun, fixed in W (the position is transformed by the current modelview), plus ambient.
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat sun_W[4] = {0.35f, -0.5f, 1.0f, 0.0f};
  const GLfloat ambient[4] = {0.42f, 0.42f, 0.45f, 1.0f};
  const GLfloat diffuse[4] = {0.65f, 0.65f, 0.62f, 1.0f};
  const GLfloat no_light[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, sun_W);
  glLightfv(GL_LIGHT0, GL_AMBIENT, no_light);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, no_light);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glShadeModel(GL_SMOOTH);

  // Opaque geometry: static scene, then the drone in its true pose.
  for (const auto& prim : scene.primitives) draw_primitive(prim);
  glPushMatrix();
  gl_multiply(pose_of(scene.drone));
  draw_drone(scene.airframe, false);
  glPopMatrix();

  // Trail: unlit polyline of past positions.
  if (scene.trail_W.size() >= 2) {
    glDisable(GL_LIGHTING);
    glLineWidth(2.0f);
    gl_colour(Palette::kTrail);
    glBegin(GL_LINE_STRIP);
    for (const auto& p : scene.trail_W) glVertex3dv(p.data());
    glEnd();
    glEnable(GL_LIGHTING);
  }

  // Ghost of the goal pose last: blended, depth-tested but not written, so it never hides the drone.
  if (scene.goal_X_WB) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glPushMatrix();
    gl_multiply(*scene.goal_X_WB);
    draw_drone(scene.airframe, true);
    glPopMatrix();
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  return end_frame();
}

Eigen::Isometry3d goal_pose(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_axis_W) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z_axis_W.normalized()).toRotationMatrix();
  X.translation() = p_W;
  return X;
}

}  // namespace perch::viewer
