#include "physics/airframe.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "physics/data_dir.h"

namespace perch::physics {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& field, const std::string& rule,
                       const std::string& got) {
  throw std::runtime_error("airframe " + where + ": " + field + " " + rule + ", got " + got);
}

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

// Reads the whole file's keys strictly: a missing required key, a wrong type or an unknown key
// (most often a typo) is an error naming the key.
class Reader {
 public:
  Reader(const toml::table& table, std::string where, std::string prefix)
      : table_(table), where_(std::move(where)), prefix_(std::move(prefix)) {}

  double number(const std::string& key, std::optional<double> fallback = std::nullopt) {
    const toml::node* node = table_.get(key);
    if (node == nullptr) {
      if (fallback) return *fallback;
      fail(where_, prefix_ + key, "is required (a number)", "nothing");
    }
    const std::optional<double> v = node->value<double>();
    if (!v || !node->is_number()) fail(where_, prefix_ + key, "must be a number", type_name(*node));
    return *v;
  }

  std::string text(const std::string& key) {
    const toml::node* node = table_.get(key);
    if (node == nullptr) fail(where_, prefix_ + key, "is required (a string)", "nothing");
    const std::optional<std::string> v = node->value<std::string>();
    if (!v) fail(where_, prefix_ + key, "must be a string", type_name(*node));
    return *v;
  }

  Eigen::Vector3d vector3(const std::string& key, std::optional<Eigen::Vector3d> fallback = std::nullopt) {
    const toml::node* node = table_.get(key);
    if (node == nullptr) {
      if (fallback) return *fallback;
      fail(where_, prefix_ + key, "is required (an array of 3 numbers)", "nothing");
    }
    const toml::array* array = node->as_array();
    if (array == nullptr || array->size() != 3) {
      fail(where_, prefix_ + key, "must be an array of 3 numbers",
           array ? std::to_string(array->size()) + " elements" : type_name(*node));
    }
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      const toml::node& element = *array->get(static_cast<size_t>(i));
      const std::optional<double> v = element.value<double>();
      if (!v || !element.is_number()) {
        fail(where_, prefix_ + key + "[" + std::to_string(i) + "]", "must be a number", type_name(element));
      }
      out[i] = *v;
    }
    return out;
  }

  const toml::array* array_of_tables(const std::string& key) {
    const toml::node* node = table_.get(key);
    if (node == nullptr) fail(where_, prefix_ + key, "is required (an array of tables [[" + key + "]])", "nothing");
    const toml::array* array = node->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      fail(where_, prefix_ + key, "must be an array of tables [[" + key + "]]", type_name(*node));
    }
    return array;
  }

  /// Checked before reading, so a misspelt key is reported as such, not as a missing one.
  void reject_unknown_keys(std::initializer_list<const char*> known) const {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (std::none_of(known.begin(), known.end(), [&](const char* n) { return k == n; })) {
        fail(where_, prefix_ + k, "is not a known field (typo?)", "it");
      }
    }
  }

 private:
  static std::string type_name(const toml::node& node) {
    std::ostringstream os;
    os << node.type();
    return os.str();
  }

  const toml::table& table_;
  std::string where_;
  std::string prefix_;
};

}  // namespace

void validate_airframe(const Airframe& a, const std::string& where) {
  auto finite = [&](const std::string& field, double v) {
    if (!std::isfinite(v)) fail(where, field, "must be finite", str(v));
  };
  auto positive = [&](const std::string& field, double v, const std::string& unit) {
    finite(field, v);
    if (!(v > 0.0)) fail(where, field, "must be > 0 " + unit, str(v));
  };
  auto non_negative = [&](const std::string& field, double v, const std::string& unit) {
    finite(field, v);
    if (!(v >= 0.0)) fail(where, field, "must be >= 0 " + unit, str(v));
  };
  if (a.name.empty()) fail(where, "name", "must not be empty", "\"\"");
  positive("mass_kg", a.mass_kg, "kg");
  for (int i = 0; i < 3; ++i) {
    positive("inertia_diag_kgm2[" + std::to_string(i) + "]", a.inertia_diag_kgm2[i], "kg m^2");
  }
  // A physical rigid body's principal moments obey the triangle inequality.
  const Eigen::Vector3d& I = a.inertia_diag_kgm2;
  if (I.x() + I.y() < I.z() * (1 - 1e-9) || I.y() + I.z() < I.x() * (1 - 1e-9) || I.z() + I.x() < I.y() * (1 - 1e-9)) {
    fail(where, "inertia_diag_kgm2", "must satisfy the triangle inequality (each <= sum of the others)", str(I));
  }
  if (a.rotors.empty()) fail(where, "rotors", "must list at least one [[rotors]] table", "0");
  for (size_t i = 0; i < a.rotors.size(); ++i) {
    const std::string f = "rotors[" + std::to_string(i) + "]";
    if (!a.rotors[i].p_BR_B.allFinite()) fail(where, f + ".p_BR_B_m", "must be finite", str(a.rotors[i].p_BR_B));
    if (a.rotors[i].yaw_sign != 1 && a.rotors[i].yaw_sign != -1) {
      fail(where, f + ".yaw_sign", "must be +1 or -1", std::to_string(a.rotors[i].yaw_sign));
    }
  }
  positive("thrust_coefficient", a.thrust_coefficient, "N/(rad/s)^2");
  non_negative("moment_coefficient", a.moment_coefficient, "N m/(rad/s)^2");
  non_negative("rotor_speed_min_radps", a.rotor_speed_min_radps, "rad/s");
  finite("rotor_speed_max_radps", a.rotor_speed_max_radps);
  if (!(a.rotor_speed_max_radps > a.rotor_speed_min_radps)) {
    fail(where, "rotor_speed_max_radps", "must be > rotor_speed_min_radps (" + str(a.rotor_speed_min_radps) + ")",
         str(a.rotor_speed_max_radps));
  }
  const double max_thrust_n =
      static_cast<double>(a.rotors.size()) * a.thrust_coefficient * a.rotor_speed_max_radps * a.rotor_speed_max_radps;
  const double weight_n = a.mass_kg * 9.80665;
  if (max_thrust_n <= weight_n) {
    fail(where, "rotor_speed_max_radps", "must give a total thrust above the weight " + str(weight_n) + " N",
         str(a.rotor_speed_max_radps) + " rad/s (" + str(max_thrust_n) + " N)");
  }
  non_negative("motor_time_constant_s", a.motor_time_constant_s, "s");
  non_negative("air_density_kgpm3", a.air_density_kgpm3, "kg/m^3");
  for (int i = 0; i < 3; ++i) {
    non_negative("drag_area_m2[" + std::to_string(i) + "]", a.drag_area_m2[i], "m^2");
    non_negative("drag_coefficient[" + std::to_string(i) + "]", a.drag_coefficient[i], "");
    positive("body_half_extents_m[" + std::to_string(i) + "]", a.body_half_extents_m[i], "m");
  }
  if (a.feet.size() < 3)
    fail(where, "feet", "must list at least 3 [[feet]] tables to stand", std::to_string(a.feet.size()));
  for (size_t i = 0; i < a.feet.size(); ++i) {
    const std::string f = "feet[" + std::to_string(i) + "]";
    if (!a.feet[i].p_BF_B.allFinite()) fail(where, f + ".p_BF_B_m", "must be finite", str(a.feet[i].p_BF_B));
    positive(f + ".radius_m", a.feet[i].radius_m, "m");
    // A foot must reach below the frame box, or the frame would touch down first.
    if (a.feet[i].p_BF_B.z() - a.feet[i].radius_m >= -a.body_half_extents_m.z()) {
      fail(where, f + ".p_BF_B_m",
           "must put the foot's bottom below the frame box (z - r < -" + str(a.body_half_extents_m.z()) + " m)",
           str(a.feet[i].p_BF_B));
    }
  }
  non_negative("arm_length_m", a.arm_length_m, "m");
  non_negative("rotor_radius_m", a.rotor_radius_m, "m");
  non_negative("contact_friction", a.contact_friction, "");
  non_negative("contact_restitution", a.contact_restitution, "");
  if (a.contact_restitution > 1.0) fail(where, "contact_restitution", "must be <= 1", str(a.contact_restitution));
}

Airframe load_airframe(const std::filesystem::path& file) {
  const std::string where = file.string();
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "airframe " << where << ": TOML syntax error at line " << e.source().begin.line << ", column "
       << e.source().begin.column << ": " << e.description();
    throw std::runtime_error(os.str());
  }

  Reader r(root, where, "");
  r.reject_unknown_keys({"name", "source", "mass_kg", "inertia_diag_kgm2", "thrust_coefficient", "moment_coefficient",
                         "rotor_speed_min_radps", "rotor_speed_max_radps", "motor_time_constant_s", "air_density_kgpm3",
                         "drag_area_m2", "drag_coefficient", "body_half_extents_m", "arm_length_m", "rotor_radius_m",
                         "contact_friction", "contact_restitution", "rotors", "feet"});
  Airframe a;
  a.name = r.text("name");
  a.source = r.text("source");
  a.mass_kg = r.number("mass_kg");
  a.inertia_diag_kgm2 = r.vector3("inertia_diag_kgm2");
  a.thrust_coefficient = r.number("thrust_coefficient");
  a.moment_coefficient = r.number("moment_coefficient");
  a.rotor_speed_min_radps = r.number("rotor_speed_min_radps");
  a.rotor_speed_max_radps = r.number("rotor_speed_max_radps");
  a.motor_time_constant_s = r.number("motor_time_constant_s");
  a.air_density_kgpm3 = r.number("air_density_kgpm3", 1.225);
  a.drag_area_m2 = r.vector3("drag_area_m2");
  a.drag_coefficient = r.vector3("drag_coefficient");
  a.body_half_extents_m = r.vector3("body_half_extents_m");
  a.arm_length_m = r.number("arm_length_m", 0.0);
  a.rotor_radius_m = r.number("rotor_radius_m", 0.0);
  a.contact_friction = r.number("contact_friction", 1.0);
  a.contact_restitution = r.number("contact_restitution", 1.0);

  const toml::array* rotors = r.array_of_tables("rotors");
  for (size_t i = 0; i < rotors->size(); ++i) {
    Reader rr(*rotors->get(i)->as_table(), where, "rotors[" + std::to_string(i) + "].");
    rr.reject_unknown_keys({"p_BR_B_m", "yaw_sign"});
    RotorSpec rotor;
    rotor.p_BR_B = rr.vector3("p_BR_B_m");
    const double sign = rr.number("yaw_sign");
    if (sign != 1.0 && sign != -1.0)
      fail(where, "rotors[" + std::to_string(i) + "].yaw_sign", "must be +1 or -1", str(sign));
    rotor.yaw_sign = static_cast<int>(sign);
    a.rotors.push_back(rotor);
  }
  const toml::array* feet = r.array_of_tables("feet");
  for (size_t i = 0; i < feet->size(); ++i) {
    Reader fr(*feet->get(i)->as_table(), where, "feet[" + std::to_string(i) + "].");
    fr.reject_unknown_keys({"p_BF_B_m", "radius_m"});
    FootSpec foot;
    foot.p_BF_B = fr.vector3("p_BF_B_m");
    foot.radius_m = fr.number("radius_m");
    a.feet.push_back(foot);
  }

  if (a.arm_length_m == 0.0) {
    for (const RotorSpec& rotor : a.rotors) a.arm_length_m = std::max(a.arm_length_m, rotor.p_BR_B.head<2>().norm());
  }
  validate_airframe(a, where);
  return a;
}

std::filesystem::path airframe_directory() {
  if (const char* dir = std::getenv("PERCH_AIRFRAME_DIR"); dir != nullptr && *dir != '\0') return dir;
  return data_dir() / "physics" / "airframes";
}

Airframe load_airframe_by_name(const std::string& name) {
  const std::filesystem::path dir = airframe_directory();
  const std::filesystem::path file = dir / (name + ".toml");
  if (!std::filesystem::exists(file)) {
    std::string known;
    if (std::filesystem::is_directory(dir)) {
      std::set<std::string> names;
      for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() == ".toml") names.insert(entry.path().stem().string());
      }
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    }
    throw std::runtime_error("airframe \"" + name + "\": no file " + file.string() +
                             " (known: " + (known.empty() ? "none" : known) + ")");
  }
  return load_airframe(file);
}

double com_height_on_feet_m(const Airframe& airframe) {
  double depth_m = 0.0;
  for (const FootSpec& foot : airframe.feet) depth_m = std::max(depth_m, -foot.p_BF_B.z() + foot.radius_m);
  return depth_m;
}

Eigen::Vector3d landing_point_W(const Airframe& airframe, const PlateFrame& plate, double clearance_m) {
  return plate.p_WP_W + plate.normal_W() * (com_height_on_feet_m(airframe) + clearance_m);
}

}  // namespace perch::physics
