#pragma once
// The particles' own answer to "has the droplet split?" (FIG. 1 (a), 7.5 s: the daughters "fully
// detach from each other"): the droplet beads' contact graph and its connected components. The
// tracker's split call is scored against the detachment this gives (docs/rendering.md, "Split
// truth").
//
// Two droplet beads are joined when their surfaces are within `gap` of each other. A strict
// overlap test would flicker at the vibration's 10 Hz: while the bed is thrown (FIG. 2 (a)–(b))
// most contacts open by a small fraction of a diameter without the droplet coming apart. A
// component counts as a daughter when it holds at least `min_fraction` of the droplet's beads,
// so beads shed into trails (FIG. 4, μ = 0) or diffusing alone are not daughters.
#include <cstdint>
#include <span>
#include <vector>

namespace gd::sim::render {

struct ComponentSettings {
  double gap_fraction = 0.25;  // joining gap as a fraction of the smallest droplet diameter
  double min_fraction = 0.10;  // a daughter holds at least this share of the droplet's beads
  double persist_s = 0.2;      // detachment: daughters ≥ 2 from then on for two periods (0.1 s)
};

struct DropletComponents {
  int beads = 0;      // droplet beads considered
  int daughters = 0;  // components with ≥ min_fraction of them
  // Shares of the two largest components (0 where there is none).
  double largest = 0, second = 0;
  // Per bead (same order as the ids given): its component, numbered from 0 by falling size.
  std::vector<std::int32_t> label;
};

// xyz: positions (3N, id order); radius (N); ids: the droplet beads to consider.
DropletComponents droplet_components(std::span<const double> xyz, std::span<const double> radius,
                                     std::span<const std::int32_t> ids,
                                     const ComponentSettings& s = {});

// The detachment time: the first time from which `daughters` stays ≥ 2 for at least persist_s
// (NaN when it never does). times and daughters are per frame, times increasing.
double detachment_time(std::span<const double> times, std::span<const int> daughters,
                       double persist_s);

}  // namespace gd::sim::render
