#pragma once
// Ground truth beside a rendered clip (truth.h5), one group per frame k:
//   /frames/<k:06d>/droplet_mask  (H, W) uint8  255 where a droplet bead is what the camera sees
//   /frames/<k:06d>/droplet_px    (M, 2) [px]   centres (x, y) of the droplet beads seen
//   /frames/<k:06d>/droplet_ids   (M) int32     their particle ids
//   /frames/<k:06d>/bulk_u, bulk_v (ny, nx) [px/frame] mean displacement from frame k to k+1 of
//                                  the bulk beads seen in each window of piv's final grid
//                                  (NaN where a window sees no bulk bead, and in the last frame)
//   /frames/<k:06d>/bulk_pixels   (ny, nx) int32 pixels of bulk beads each window averaged
//   attributes: time [s], container_displacement [m]
//   /edges (F, 4) [px]  left x, y, right x, y: the droplet's leading edges (NaN: none)
//   /time (F) [s]; /grid/x (nx), /grid/y (ny) [px] window centres, attributes window, overlap
//   /particles/kind (N) uint8  0 bulk, 1 tracer, 2 droplet (by particle id)
//   /droplet_daughters (F) int32   components of the droplet beads' contact graph holding
//                                  ≥ min_fraction of them (all beads, not only those seen)
//   /droplet_shares (F, 2)        shares of the two largest components
//   attribute detachment_time [s] the first time from which daughters ≥ 2 for persist_s (NaN:
//                                  none), with gap_fraction, min_fraction, persist_s
//                                  (droplet_components.hpp)
//   /droplet_daughters_seen (F) int32, attribute detachment_time_seen [s]: the same for the
//                                  droplet beads the camera sees (the front layer): where the
//                                  picture parts, which can be long before the beads behind do
//                                  (docs/rendering.md, "Split truth")
// Leading edges follow the tracker's definition (SM S1, core/leading_edges.hpp): its slice
// width, inset and slice grid, applied to the droplet region the beads seen form (the mask
// closed over one droplet-bead diameter, components below the tracker's minimum area dropped).
#include <array>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/h5_file.hpp"
#include "core/leading_edges.hpp"
#include "core/piv_grid.hpp"
#include "sim/render/droplet_components.hpp"
#include "sim/render/frame_renderer.hpp"

namespace gd::sim::render {

// Dataset names shared by the writer and the reader.
namespace truth_names {
inline constexpr const char* kMask = "droplet_mask";
inline constexpr const char* kDropletPx = "droplet_px";
inline constexpr const char* kDropletIds = "droplet_ids";
inline constexpr const char* kU = "bulk_u";
inline constexpr const char* kV = "bulk_v";
inline constexpr const char* kBulkPixels = "bulk_pixels";
inline constexpr const char* kEdges = "edges";
inline constexpr const char* kTime = "time";
inline constexpr const char* kGridX = "grid/x";
inline constexpr const char* kGridY = "grid/y";
inline constexpr const char* kKind = "particles/kind";
inline constexpr const char* kDaughters = "droplet_daughters";
inline constexpr const char* kShares = "droplet_shares";
inline constexpr const char* kDetachment = "detachment_time";
inline constexpr const char* kDaughtersSeen = "droplet_daughters_seen";
inline constexpr const char* kDetachmentSeen = "detachment_time_seen";
}  // namespace truth_names
std::string truth_frame_group(long frame);

struct TruthSettings {
  int window = 32;  // piv's final pass (64,64,32,32 at 50 % overlap by default)
  double overlap = 0.5;
  // The leading-edge rule's defaults, which the tracker uses too (core/leading_edges.hpp).
  int slice_px = LeadingEdgeDefaults::kSlicePx;
  int inset_slices = LeadingEdgeDefaults::kInsetSlices;
  bool anchored_slices = LeadingEdgeDefaults::kAnchored;
  double droplet_mm = 1.1;
  double min_area_mm2 = LeadingEdgeDefaults::kMinAreaMm2;
  ComponentSettings components;
  static TruthSettings from_tools();  // the defaults of piv and track themselves
};

struct FrameTruth {
  long frame = 0;
  double time = 0, delta = 0;
  cv::Mat droplet_mask;  // CV_8U
  std::vector<double> droplet_px;
  std::vector<std::int32_t> droplet_ids;
  cv::Mat u, v;            // CV_64F (ny, nx)
  cv::Mat bulk_pixels;     // CV_32S
  double edges[4];         // left x, y, right x, y
  int daughters = 0;       // of the droplet beads' contact graph
  int daughters_seen = 0;  // of the graph of the droplet beads the camera sees
  double shares[2] = {0, 0};
};

class TruthBuilder {
 public:
  TruthBuilder(const FrameRenderer& r, const TruthSettings& s);
  const WindowGrid& grid() const { return grid_; }
  // ids: the renderer's id image at the frame; xyz_now, xyz_next: positions (3N) at the frame
  // and at the next one (empty: no next frame), with their container displacements.
  // The result lives in the builder until the next call.
  const FrameTruth& build(long frame, double t, double delta, const cv::Mat& ids,
                          std::span<const double> xyz_now, std::span<const double> xyz_next,
                          double delta_next);

 private:
  const FrameRenderer& r_;
  TruthSettings s_;
  WindowGrid grid_;
  // Scratch kept between frames (fresh memory costs page faults).
  cv::Mat bulk_, du_, dv_, sb_, su_, sv_, region_, lab_, stats_, cent_;
  std::vector<char> seen_;
  std::vector<std::int32_t> droplet_all_;  // every droplet bead's id
  FrameTruth f_;
};

class TruthWriter {
 public:
  TruthWriter(const std::filesystem::path& path, const Provenance& prov, const WindowGrid& grid,
              const TruthSettings& s, const std::vector<BeadKind>& kinds);
  void write(const FrameTruth& f);
  void commit();

 private:
  H5Writer w_;
  TruthSettings s_;
  std::vector<double> edges_, time_, shares_;
  std::vector<int> daughters_, daughters_seen_;
};

class TruthReader {
 public:
  explicit TruthReader(const std::filesystem::path& path);
  long frames() const { return static_cast<long>(time_.size()); }
  double time(long k) const { return time_[static_cast<std::size_t>(k)]; }
  // Left x, y, right x, y [px] of frame k.
  std::array<double, 4> edges(long k) const;
  cv::Mat droplet_mask(long k) const;
  std::vector<cv::Point2d> droplet_px(long k) const;
  cv::Mat bulk_u(long k) const;
  cv::Mat bulk_v(long k) const;
  cv::Mat bulk_pixels(long k) const;
  std::vector<double> grid_x() const;
  std::vector<double> grid_y() const;
  std::vector<BeadKind> kinds() const;
  // Per frame: daughters of the contact graph (empty for a file written before they were).
  std::vector<int> daughters() const;
  double detachment_time() const;  // [s]; NaN: none, or a file without it
  // The same for the droplet beads the camera sees (empty / NaN in files from before them).
  std::vector<int> daughters_seen() const;
  double detachment_time_seen() const;
  const H5Reader& h5() const { return r_; }

 private:
  cv::Mat grid_field(long k, const char* name, int type) const;
  // A per-frame int32 dataset (empty when absent) and a root attribute (NaN when absent).
  std::vector<int> daughter_counts(const char* dataset) const;
  double root_number(const char* attribute) const;
  H5Reader r_;
  std::vector<double> time_, edges_;
};

}  // namespace gd::sim::render
