#include "tracking/components.hpp"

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

}  // namespace gd::tracking
