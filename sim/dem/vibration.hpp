#pragma once
// The container's vertical vibration δ(t) = A sin(2πft) (II.A, II.B.2). The problem is solved
// in the container's frame, where the walls are at rest and every particle feels the inertial
// force −m δ̈(t) on top of gravity. With y up, g_eff,y(t) = −g − δ̈(t) = −(g − A(2πf)² sin 2πft):
// the bed is lightest at the top of the stroke and pressed hardest at its bottom.
// (docs/architecture.md's "g + A(2πf)² sin(2πft)" is the same for δ = −A sin 2πft; we keep the
// paper's δ = +A sin.) docs/architecture.md allows this or kinematic walls; we solve in the
// container frame, so positions and velocities in the snapshots are relative to the container (what
// PIV on the bed measures).
#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct Vibration {
  double amplitude = 0;  // A [m]
  double frequency = 0;  // f [Hz]
  double phase = 0;      // [rad], δ = A sin(2πft + phase)

  double displacement(double t) const;  // δ(t) [m]
  double velocity(double t) const;      // δ̇(t) [m/s]
  double acceleration(double t) const;  // δ̈(t) [m/s²]
  // Γ = A(2πf)²/g
  double gamma(double g) const;
  // Gravity seen in the container frame, g_lab − δ̈(t)·ŷ (ŷ vertical, up).
  Vec3 effective_gravity(Vec3 g_lab, double t) const;
};

}  // namespace gd::sim
