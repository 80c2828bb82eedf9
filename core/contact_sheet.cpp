#include "core/contact_sheet.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd {

std::vector<long> sheet_picks(long selected, int n) {
  std::vector<long> out;
  if (selected <= 0 || n <= 0) return out;
  if (selected <= n || n == 1) {
    for (long k = 0; k < std::min<long>(selected, n); ++k) out.push_back(k);
    return out;
  }
  for (int i = 0; i < n; ++i)
    out.push_back(std::lround(static_cast<double>(i) * static_cast<double>(selected - 1) /
                              static_cast<double>(n - 1)));
  return out;
}

namespace {

constexpr int kMargin = 8, kLabel = 20, kTitle = 26;
const cv::Scalar kInk(235, 235, 235), kPaper(32, 32, 32);

cv::Mat as_bgr8(const cv::Mat& in) {
  cv::Mat m = in;
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U) throw Error("contact sheet", "frames must be 8 or 16 bit");
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  return m;
}

std::string label(const SheetFrame& f) {
  std::ostringstream s;
  s << "frame " << f.index;
  if (f.t_s >= 0) {
    s.setf(std::ios::fixed);
    s.precision(3);
    s << "   t = " << f.t_s << " s";
  }
  return s.str();
}

}  // namespace

cv::Mat render_contact_sheet(const std::vector<SheetFrame>& frames, int columns, int tile_width,
                             const std::string& title) {
  if (frames.empty()) throw Error("contact sheet", "no frames to show");
  if (columns < 1 || tile_width < 16) throw Error("contact sheet", "needs a column and 16 px");
  const cv::Size src = frames.front().image.size();
  const int w = std::min(tile_width, src.width);
  const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(src.height) * w /
                                                         static_cast<double>(src.width))));
  const int cols = std::min<int>(columns, static_cast<int>(frames.size()));
  const int rows = static_cast<int>((frames.size() + static_cast<std::size_t>(cols) - 1) /
                                    static_cast<std::size_t>(cols));
  cv::Mat sheet(kTitle + rows * (h + kLabel + kMargin) + kMargin, cols * (w + kMargin) + kMargin,
                CV_8UC3, kPaper);
  cv::putText(sheet, title, {kMargin, kTitle - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1,
              cv::LINE_AA);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    const cv::Point at(kMargin + c * (w + kMargin), kTitle + r * (h + kLabel + kMargin));
    cv::Mat tile;
    // INTER_AREA: a reduced frame keeps its particles' brightness instead of aliasing them.
    cv::resize(as_bgr8(frames[i].image), tile, {w, h}, 0, 0, cv::INTER_AREA);
    tile.copyTo(sheet(cv::Rect(at, tile.size())));
    cv::putText(sheet, label(frames[i]), {at.x, at.y + h + kLabel - 6}, cv::FONT_HERSHEY_SIMPLEX,
                0.42, kInk, 1, cv::LINE_AA);
  }
  return sheet;
}

}  // namespace gd
