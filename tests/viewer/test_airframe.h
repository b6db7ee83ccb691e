#pragma once
// A fixed X-quad for the viewer tests, built in code so the tests pin their own geometry.
#include "physics/airframe.h"

namespace perch::viewer::testing {

inline physics::Airframe test_quad() {
  physics::Airframe af;
  af.name = "test_quad";
  af.mass_kg = 1.0;
  af.body_half_extents_m = Eigen::Vector3d(0.08, 0.08, 0.03);
  const double a = 0.2;  // rotor hub offset along x and y, m
  af.rotors = {{Eigen::Vector3d(a, -a, 0.03), 1},
               {Eigen::Vector3d(-a, a, 0.03), 1},
               {Eigen::Vector3d(a, a, 0.03), -1},
               {Eigen::Vector3d(-a, -a, 0.03), -1}};
  for (const double x : {0.07, -0.07}) {
    for (const double y : {0.07, -0.07}) af.feet.push_back({Eigen::Vector3d(x, y, -0.12), 0.012});
  }
  af.rotor_radius_m = 0.1;
  return af;
}

}  // namespace perch::viewer::testing
