#pragma once
// Walls: planes n·x = offset, acting on the side n points to. The container's faces are six of
// them; the contact law treats a wall as a particle of the wall type with R* = R_i, m* = m_i
// (docs/architecture.md). The problem is solved in the container's frame, so walls never move: the
// vibration enters as the effective gravity of sim/dem/vibration.hpp instead.
#include <string>
#include <vector>

#include "sim/dem/vec3.hpp"

namespace gd::sim {

struct PlaneWall {
  Vec3 normal;    // unit, pointing into the domain
  double offset;  // n·x on the plane
  std::string name;
  double distance(Vec3 p) const { return dot(normal, p) - offset; }
};

struct Box {
  double width = 0;      // x [m]
  double height = 0;     // y [m], vertical
  double thickness = 0;  // z [m]
};

class WallSet {
 public:
  void add(PlaneWall w) { walls_.push_back(std::move(w)); }
  std::size_t size() const { return walls_.size(); }
  const PlaneWall& operator[](std::size_t i) const { return walls_[i]; }
  const std::vector<PlaneWall>& walls() const { return walls_; }

  // Floor, left/right (x), front/back (z) and, with `lid`, the top of the box at its height.
  static WallSet box(const Box& b, bool lid);

 private:
  std::vector<PlaneWall> walls_;
};

}  // namespace gd::sim
