#include "sim/dem/walls.hpp"

namespace gd::sim {

WallSet WallSet::box(const Box& b, bool lid) {
  WallSet s;
  s.add({{0, 1, 0}, 0.0, "floor"});
  s.add({{1, 0, 0}, 0.0, "left"});
  s.add({{-1, 0, 0}, -b.width, "right"});
  s.add({{0, 0, 1}, 0.0, "back"});
  s.add({{0, 0, -1}, -b.thickness, "front"});
  if (lid) s.add({{0, -1, 0}, -b.height, "lid"});
  return s;
}

}  // namespace gd::sim
