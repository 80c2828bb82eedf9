#include "tracking/components.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace gd::tracking {

const Component* Components::largest() const {
  const Component* best = nullptr;
  for (const auto& c : list)
    if (!best || c.area_px > best->area_px) best = &c;
  return best;
}

cv::Mat border_zone(cv::Size size, const cv::Mat& roi) {
  cv::Mat zone(size, CV_8U, cv::Scalar(0));
  if (!roi.empty()) cv::dilate(roi == 0, zone, cv::Mat::ones(3, 3, CV_8U));
  cv::rectangle(zone, cv::Rect(0, 0, size.width, size.height), cv::Scalar(255), 1);
  return zone;
}

Components find_components(const cv::Mat& mask, double min_area_px, const cv::Mat& zone) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  // Relabel: only the components that are large enough, numbered 1..m in the order found.
  std::vector<int> remap(static_cast<std::size_t>(n), 0);
  Components out;
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area_px) continue;
    Component c;
    c.label = static_cast<int>(out.list.size()) + 1;
    c.area_px = area;
    c.bbox = {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
              stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)};
    c.centroid = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    remap[static_cast<std::size_t>(i)] = c.label;
    out.list.push_back(c);
  }
  out.labels = cv::Mat(labels.size(), CV_32S);
  for (int y = 0; y < labels.rows; ++y) {
    const int* in = labels.ptr<int>(y);
    int* o = out.labels.ptr<int>(y);
    const uchar* z = zone.empty() ? nullptr : zone.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const int l = remap[static_cast<std::size_t>(in[x])];
      o[x] = l;
      const bool edge = x == 0 || y == 0 || x == labels.cols - 1 || y == labels.rows - 1;
      if (l > 0 && (edge || (z && z[x])))
        out.list[static_cast<std::size_t>(l - 1)].touches_border = true;
    }
  }
  return out;
}

Components components_from_labels(cv::Mat labels, int n, const cv::Mat& zone) {
  Components out;
  out.list.resize(static_cast<std::size_t>(std::max(0, n)));
  std::vector<cv::Point> lo(out.list.size(), {labels.cols, labels.rows}), hi(out.list.size());
  std::vector<double> sx(out.list.size(), 0.0), sy(out.list.size(), 0.0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uchar* z = zone.empty() ? nullptr : zone.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] <= 0 || l[x] > n) continue;
      const auto i = static_cast<std::size_t>(l[x] - 1);
      Component& c = out.list[i];
      c.area_px += 1.0;
      sx[i] += x;
      sy[i] += y;
      lo[i] = {std::min(lo[i].x, x), std::min(lo[i].y, y)};
      hi[i] = {std::max(hi[i].x, x), std::max(hi[i].y, y)};
      const bool edge = x == 0 || y == 0 || x == labels.cols - 1 || y == labels.rows - 1;
      if (edge || (z && z[x])) c.touches_border = true;
    }
  }
  for (std::size_t i = 0; i < out.list.size(); ++i) {
    Component& c = out.list[i];
    c.label = static_cast<int>(i) + 1;
    if (c.area_px > 0) {
      c.bbox = cv::Rect(lo[i], hi[i] + cv::Point(1, 1));
      c.centroid = {sx[i] / c.area_px, sy[i] / c.area_px};
    }
  }
  out.labels = std::move(labels);
  return out;
}

}  // namespace gd::tracking
