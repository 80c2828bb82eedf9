#pragma once
// One `piv` run from footage to files: frame pairs streamed from any gd::FrameSource, the
// multipass on each pair, N-field averaging, then HDF5 / CSV / PNG / overlay video. Outputs are
// created only once the first field exists and committed only when everything succeeded, so a
// failure leaves nothing under the output names.
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/mat_file.hpp"
#include "core/provenance.hpp"
#include "piv/multipass.hpp"
#include "piv/pair_stream.hpp"
#include "piv/particle_image_stats.hpp"
#include "piv/preprocess.hpp"

namespace gd {
class OutputSet;
}

namespace gd::piv {

struct PivJob {
  std::vector<std::string> inputs;  // two images, or one video / sequence spec
  PivSettings settings;
  PairSelection selection;
  int average = 1;           // fields averaged per output field
  bool average_all = false;  // every pair field, plus the mean and RMS over all (HDF5 mean/, rms/)
  PreprocessSettings preprocess;            // applied to both frames of every pair
  std::string mask_file;                    // non-zero pixels masked
  std::vector<std::string> mask_polygons;   // "x,y;x,y;..." interiors masked
  std::string roi;                          // "x,y,w,h"
  Calibration calibration;                  // fps 0: taken from the footage when it says
  std::vector<std::string> outputs;         // .h5/.hdf5 (+ .xdmf sidecar), .csv or .mat each
  MatVersion mat_version = MatVersion::V5;  // of the .mat outputs
  std::string plot;                         // PNG of one field
  int plot_field = 0;                       // which output field goes into the PNG
  std::string overlay;                      // overlay video
  double speed_max = 0.0;                   // colour scale of PNG and video (0: automatic)
  bool quiet = false;
};

struct PivJobSummary {
  long pairs = 0, fields = 0;
  int nx = 0, ny = 0;
  std::size_t valid = 0, replaced = 0, masked = 0, failed = 0, no_signal = 0;  // all fields
  double seconds = 0;
  ParticleImageStats particles;  // estimated from the first frame A
  std::string warning;           // one line, empty when nothing looks wrong
};

// The granular-aware warning (docs/piv.md, "Warnings"): more than 20 % of the unmasked vectors
// replaced, or particle images too large for the windows, with the flags that fit; empty
// otherwise.
std::string piv_warning(const PivJobSummary& sum, const PivSettings& s);

// Checks what can be checked before reading any frame (output names, options); gd::Error.
void check_job(const PivJob& job);
// Declares the job's inputs and outputs in `outputs` (checks them before any work).
void declare_piv_io(const PivJob& job, OutputSet& outputs);
PivJobSummary run_piv_job(const PivJob& job, Provenance provenance);

}  // namespace gd::piv
