#include "piv/piv_mask.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/image_file.hpp"
#include "core/mat_file.hpp"

namespace gd::piv {

namespace {
std::string size_text(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}
}  // namespace

cv::Mat read_mask(const std::string& path, cv::Size frame_size) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path, "no such mask file");
  cv::Mat m;
  if (std::filesystem::path(path).extension() == ".mat") {
    // MATPIV's polymask.mat: the struct `maske` whose `msk` is the frame-sized mask, 1 = masked.
    const MatReader in(path);
    if (!in.has("maske")) throw Error(path, "no struct 'maske' (not MATPIV's polymask.mat)");
    const MatArray a = in.read_field("maske", "msk");
    if (a.dims.size() != 2) throw Error(path + ": maske.msk", "is not a matrix");
    m = cv::Mat(static_cast<int>(a.dims[0]), static_cast<int>(a.dims[1]), CV_8U);
    for (int j = 0; j < m.rows; ++j)
      for (int i = 0; i < m.cols; ++i)
        m.at<std::uint8_t>(j, i) =
            a.data[static_cast<std::size_t>(i) * a.dims[0] + static_cast<std::size_t>(j)] != 0 ? 1
                                                                                               : 0;
  } else {
    m = read_grey_image(path, "mask");
  }
  if (m.size() != frame_size)
    throw Error(path, "mask is " + size_text(m.size()) + " px but the frames are " +
                          size_text(frame_size) + " px");
  cv::Mat out;
  cv::compare(m, 0, out, cv::CMP_NE);  // 255 where masked
  return out;
}

std::vector<cv::Point2d> parse_polygon(const std::string& text, const std::string& key) {
  std::vector<cv::Point2d> poly;
  std::stringstream all(text);
  std::string item;
  while (std::getline(all, item, ';')) {
    std::istringstream in(item);
    double x = 0, y = 0;
    char comma = 0;
    if (!(in >> x >> comma >> y) || comma != ',' || !(in >> std::ws).eof() || !std::isfinite(x) ||
        !std::isfinite(y))
      throw Error::at_key("", key, "expected 'x1,y1;x2,y2;...', got '" + text + "'");
    poly.emplace_back(x, y);
  }
  if (poly.size() < 3) throw Error::at_key("", key, "a polygon needs at least 3 points");
  return poly;
}

void add_polygon(cv::Mat& mask, cv::Size frame_size, const std::vector<cv::Point2d>& polygon) {
  if (mask.empty()) mask = cv::Mat::zeros(frame_size, CV_8U);
  // fillPoly works on integer vertices; 4 fractional bits keep subpixel vertices.
  constexpr int shift = 4;
  std::vector<cv::Point> pts;
  for (const auto& p : polygon)
    pts.emplace_back(static_cast<int>(std::lround(p.x * (1 << shift))),
                     static_cast<int>(std::lround(p.y * (1 << shift))));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255), cv::LINE_8, shift);
}

cv::Rect parse_roi(const std::string& text, cv::Size frame, const std::string& key) {
  std::istringstream in(text);
  int x = 0, y = 0, w = 0, h = 0;
  char c1 = 0, c2 = 0, c3 = 0;
  if (!(in >> x >> c1 >> y >> c2 >> w >> c3 >> h) || c1 != ',' || c2 != ',' || c3 != ',' ||
      !(in >> std::ws).eof())
    throw Error::at_key("", key, "expected 'x,y,w,h' in pixels, got '" + text + "'");
  const cv::Rect r(x, y, w, h);
  if (w <= 0 || h <= 0 || x < 0 || y < 0 || x + w > frame.width || y + h > frame.height)
    throw Error::at_key("", key,
                        "region " + text + " is not inside the " + size_text(frame) + " px frame");
  return r;
}

}  // namespace gd::piv
