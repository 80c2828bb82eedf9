#pragma once
// Synthetic footage of two droplet lobes joined by a band that thins linearly, with the band's
// true thickness and detachment frame (tests of tracking/droplet_bodies.hpp). Unlike
// data_samples' split clip, whose band is a rectangle that particles fill by their centres, the
// band here is made of whole particles: rows of touching droplet particles spread evenly over
// its thickness T, so the white band is T thick. A band thinner than one particle diameter d
// holds no chain of particles: it is gone, and the true detachment is the first frame with T < d.
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/bead_drawing.hpp"
#include "core/frame_source.hpp"

namespace gd::testing {

struct BandClipParams {
  cv::Size size{400, 260};
  double mm_per_px = 0.39, fps = 50.0;
  int frames = 60;
  double droplet_mm = 1.1, bulk_mm = 1.7, tracer_fraction = 0.1, bulk_area_fraction = 0.5;
  double lobe_radius_mm = 10.0;
  double gap_mm = 6.0;           // between the lobes' outlines, along the line of centres
  double band_start_mm = 11.0;   // T at frame 0 ...
  int band_zero_frame = 50;      // ... falling linearly to 0 at this frame
  double band_offset_mm = -3.0;  // band centre above (< 0) the line of centres
  double sink_mm_per_frame = 0.3;
  double apart_mm_per_frame = 0.0;  // each lobe moves outwards this much per frame
  // A second droplet (a disc of this radius) to the right, apart from the lobes; 0: none.
  double second_droplet_mm = 0.0;
  // Texture and camera classes (the trust issue's split classes): the share of the droplet's
  // lattice sites that hold a droplet particle (real droplets are interleaved with bulk: ~60 %
  // of the area in the independent clip), the share of the band's sites taken by bulk beads
  // instead (black, or a tracer at tracer_fraction), read noise, a Gaussian blur of this sigma
  // (depth of field) and an illumination gradient from top to bottom.
  double coverage = 1.0;
  double band_bulk_fraction = 0.0;
  double noise_sigma = 6.0;
  double blur_px = 0.0;
  double gradient = 0.0;
  // Bulk beads in front of the droplet (a thick bed's front layer, as `sim render` films the
  // split preset): the share of a bulk-sized lattice over the lobes and the band that holds a
  // black bulk bead drawn over the droplet, moving with its lobe.
  double occluder_fraction = 0.0;
  std::uint64_t seed = 1;
};

class BandClip {
 public:
  explicit BandClip(BandClipParams p);
  const BandClipParams& params() const { return p_; }
  cv::Mat render(int frame) const;
  double band_px(int frame) const;  // the white band's thickness T (0 once it is gone)
  int detachment_frame() const;     // first frame with T < d (frames if it never detaches)
  // The angle between the two lobes' velocities (the velocity angle of edge_velocity.hpp).
  double velocity_angle_deg() const;
  double droplet_px() const { return p_.droplet_mm / p_.mm_per_px; }

 private:
  struct Disc {
    cv::Point2d c;
    double r;
  };
  std::vector<Disc> lobes(int frame) const;
  bool site_kept(std::uint64_t site, double share) const;  // stable over frames
  cv::Rect2d band(int frame) const;                        // empty once gone
  BandClipParams p_;
  std::vector<cv::Point2d> bulk_;
  std::vector<char> tracer_;
};

std::unique_ptr<gd::FrameSource> band_source(std::shared_ptr<const BandClip> clip);

}  // namespace gd::testing
