#pragma once
// Analysed cases for the validate tests: a synthetic droplet clip (data_samples) tracked and PIV'd
// through the libraries, and copies of such a case with one known change (edges shifted, α_asym
// changed, a split removed, re-timed, or the whole case re-expressed at another calibration).
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "data_samples/synthetic_droplet.hpp"

namespace gd::validate::test {

// Renders the clip to <dir>/clip.avi, tracks it into <dir>/track, PIV into <dir>/field.h5.
void make_case(const std::filesystem::path& dir, const samples::DropletClipParams& p,
               bool with_piv = true);

// Copies a case folder.
void copy_case(const std::filesystem::path& from, const std::filesystem::path& to);

// Both leading edges of every frame moved by (dx, dy) mm (the origin and masks unchanged).
void shift_edges(const std::filesystem::path& track_dir, double dx_mm, double dy_mm);

// Edits summary.json in place.
void edit_summary(const std::filesystem::path& track_dir,
                  const std::function<void(nlohmann::json&)>& edit);

// Every time (edges, splits, PIV) scaled by `factor` (the clip re-read at fps / factor).
void retime(const std::filesystem::path& case_dir, double factor);

// The clock of the track output moved by `seconds` (edges and splits), as if the footage had
// started that much later.
void offset_time(const std::filesystem::path& track_dir, double seconds);

// The same case at `factor` times the pixel resolution (mm_per_px / factor): every pixel
// coordinate p → factor·p + (factor − 1)/2, masks and PIV grids resampled exactly.
void rescale(const std::filesystem::path& case_dir, int factor);

}  // namespace gd::validate::test
