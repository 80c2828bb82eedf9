#include "sim/dem/vibration.hpp"

#include <cmath>
#include <numbers>

namespace gd::sim {

namespace {
double omega(double f) {
  return 2 * std::numbers::pi * f;
}
}  // namespace

double Vibration::displacement(double t) const {
  return amplitude * std::sin(omega(frequency) * t + phase);
}

double Vibration::velocity(double t) const {
  return amplitude * omega(frequency) * std::cos(omega(frequency) * t + phase);
}

double Vibration::acceleration(double t) const {
  const double w = omega(frequency);
  return -amplitude * w * w * std::sin(w * t + phase);
}

double Vibration::gamma(double g) const {
  const double w = omega(frequency);
  return amplitude * w * w / g;
}

Vec3 Vibration::effective_gravity(Vec3 g_lab, double t) const {
  if (amplitude == 0) return g_lab;
  return {g_lab.x, g_lab.y - acceleration(t), g_lab.z};
}

}  // namespace gd::sim
