#pragma once
// Pictures of a vector field like the seed's Fig. 1b: the frame in grey, the speed magnitude
// colour-coded over it, arrows on top — as a PNG plot through gnuplot, or as overlay video
// frames drawn with OpenCV.
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "piv/vector_field.hpp"

namespace gd {
class OutputSet;
}

namespace gd::piv {

// Speed in the plot's unit: mm/s when the calibration has scale and fps, else px/frame.
double display_speed(const VectorField& f, std::size_t k);
const char* display_speed_unit(const VectorField& f);
// Largest displayed speed over the vectors with a value (0 if none).
double max_display_speed(const VectorField& f);
// The 95th percentile of the displayed speeds of the vectors with a value (0 if none): the top of
// the colour scale by default, so that a few outliers (one vector beside a masked rod, the noise
// over a particle-free freeboard) do not paint the rest of the field one dark colour.
double robust_display_speed(const VectorField& f);
// The percentile used (for the plots' captions and tests).
inline constexpr double kDisplayPercentile = 0.95;

// The frame (8/16-bit grey) as BGR with the speed (bilinear between vector centres, colour
// map over [0, vmax]) blended in where vectors have values, and arrows drawn on top.
cv::Mat render_overlay(const cv::Mat& frame, const VectorField& f, double vmax, bool arrows = true);

// The reference arrow's length [px] (one grid step) and the speed it stands for, in the display
// unit: the 95th percentile of the vectors with a value (0 when none has one), so that most arrows
// are at most a grid step long and outliers do not shrink the rest to dots.
double arrow_reference(const VectorField& f, double* length_px);
// "t = 0.300 s   frames 0-15 (3 fields)" (no time without fps).
std::string overlay_time_stamp(const VectorField& f);
// Draws onto an overlay picture the time stamp (top left), a colour bar of [0, vmax] with its
// unit (right) and the reference arrow (bottom left).
void annotate_overlay(cv::Mat& bgr, const VectorField& f, double vmax);

// PNG of one field over its frame, with a speed colour bar, a reference arrow and axes in mm
// when the calibration has a scale (px otherwise; gnuplot, atomic). vmax <= 0: the field's
// largest speed.
void plot_field_png(const std::filesystem::path& png, const cv::Mat& frame, const VectorField& f,
                    double vmax = 0.0, OutputSet* outputs = nullptr);

// Overlay video: one annotated frame per field (FFV1 in .avi/.mkv, mp4v in .mp4; core's video
// sink offers no H.264 yet, docs/piv.md), atomic.
class OverlayVideo {
 public:
  // vmax <= 0: the largest speed of the first field, kept for the whole video.
  OverlayVideo(const std::filesystem::path& path, double fps, double vmax = 0.0,
               OutputSet* outputs = nullptr);
  ~OverlayVideo();
  void write(const cv::Mat& frame, const VectorField& f);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gd::piv
