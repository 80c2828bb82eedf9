#pragma once
// A contact sheet: a quick look at footage (frames --sheet), a grid of evenly spaced frames,
// each under its frame index and time stamp, as a lab checks a recording before analysing it.
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd {

struct SheetFrame {
  long index = 0;
  double t_s = -1.0;  // < 0: no frame rate known, only the index is printed
  cv::Mat image;      // CV_8UC1, CV_16UC1 (shown scaled to 8 bit) or CV_8UC3
};

// Which of `selected` frames (0 .. selected-1 in reading order) the sheet shows: `n` evenly
// spaced from the first to the last; all of them when there are no more than n.
std::vector<long> sheet_picks(long selected, int n);

// The sheet: `columns` tiles a row, each frame scaled to `tile_width` px wide (never enlarged),
// its label below it, `title` above the grid. 8-bit BGR.
cv::Mat render_contact_sheet(const std::vector<SheetFrame>& frames, int columns, int tile_width,
                             const std::string& title);

}  // namespace gd
