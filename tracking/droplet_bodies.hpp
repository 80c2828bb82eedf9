#pragma once
// Droplet bodies at the resolution of one droplet-particle diameter, and the necks (bands) that
// join their lobes (docs/architecture.md, Tracker, "Bands and splits"; Metzger et al., Fig. 1:
// daughters joined by a band at 3.7 s, detached at 7.5 s).
//
// The segmentation's components come from a box-filtered white fraction opened and closed with
// a disc two bulk diameters wide: that mask cuts any band thinner than about three droplet
// particles and bridges gaps of a few particles, so its components cannot say when a band is
// gone. Here the droplet region F is taken at particle resolution instead:
//  - F is where a disc of diameter d covers at least a third of the white it covers inside the
//    droplet, which bridges the notches between touching particles but no gap wider than d/2;
//  - the local width at a pixel is 2·DT − 1 px, DT its Euclidean distance to the nearest pixel
//    outside F;
//  - a lobe is a maximum of DT holding a disc of `lobe_min_diameters`·d across that stands at
//    least `lobe_persistence_diameters`·d above the level where it meets a higher maximum (the
//    merge tree of DT's superlevel sets; shallower maxima are the outline's roughness);
//  - the neck between two lobes is the widest path between them: the largest width w such
//    that a disc w across can travel from one to the other inside F (the saddle of the merge
//    tree). Lobes in separate parts of F are joined by a neck of width 0.
// (F is taken at twice the pixel resolution for the widths, and only near the components.)
// Two lobes are one body when their neck is at least `join_diameters`·d wide. The components
// are regrouped accordingly: components joined by such a neck become one body, a component
// holding lobes of several bodies is cut between them (each pixel to the nearest core).
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tracking/components.hpp"

namespace gd::tracking {

struct BodyParams {
  double droplet_px = 1.0;  // droplet-particle diameter d [px]
  double join_diameters = 1.0;
  double lobe_min_diameters = 4.0;
  double lobe_persistence_diameters = 1.0;
  // Close the holes of a droplet whose particles are interleaved with bulk before F is taken
  // (a full packing is left as it is; droplet_bodies.cpp).
  bool close_sparse_texture = true;
};

struct Lobe {
  cv::Point peak;        // pixel of the maximum of DT
  double radius_px = 0;  // its DT value
  int body = 0;          // label in Bodies::components (0: outside every body)
};

// A neck between lobes a and b (indices into Bodies::lobes) of width `width_px`.
struct Neck {
  int a = 0, b = 0;
  double width_px = 0;
};

struct Bodies {
  Components components;    // the regrouped components (bodies), labelled 1..n
  std::vector<Lobe> lobes;  // every lobe of F near the components (body 0: in none)
  // The merge tree's necks: a spanning forest of the lobes; the widest path between two lobes
  // runs along it, and its width is the narrowest neck on the way.
  std::vector<Neck> necks;
  cv::Mat region;  // F, CV_8U 0/255 (near the components only)
};

// `white`: CV_8U, non-zero = white pixel; `coarse`: the segmentation's components; `zone`: as
// for find_components().
Bodies find_bodies(const cv::Mat& white, const Components& coarse, const BodyParams& params,
                   const cv::Mat& zone);

// Thickness of the band that holds `lobes` together (indices into bodies.lobes): the
// narrowest neck on the widest paths joining them, px; 0 when some are in separate parts of
// F; NaN for fewer than two lobes.
double band_width_px(const Bodies& bodies, const std::vector<int>& lobes);

}  // namespace gd::tracking
