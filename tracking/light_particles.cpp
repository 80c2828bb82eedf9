#include "tracking/light_particles.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd::tracking {

namespace {

// Bilinear sample of a CV_32F image; false outside it.
bool sample(const cv::Mat& f, double x, double y, double& v) {
  if (x < 0.0 || y < 0.0 || x > f.cols - 1.0 || y > f.rows - 1.0) return false;
  const int x0 = std::min(static_cast<int>(x), std::max(0, f.cols - 2));
  const int y0 = std::min(static_cast<int>(y), std::max(0, f.rows - 2));
  const int x1 = std::min(x0 + 1, f.cols - 1), y1 = std::min(y0 + 1, f.rows - 1);
  const double ax = x - x0, ay = y - y0;
  const float* r0 = f.ptr<float>(y0);
  const float* r1 = f.ptr<float>(y1);
  v = (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
  return true;
}

struct RimTest {
  bool pass = false;
  double rim_radius = 0.0, score = 0.0;
  cv::Point2d fitted_centre;
};

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The rim test of the header at centre c of the lightly smoothed image s.
// Unit vectors of the rays.
std::vector<cv::Point2d> ray_directions(int rays) {
  std::vector<cv::Point2d> d(static_cast<std::size_t>(rays));
  for (int k = 0; k < rays; ++k)
    d[static_cast<std::size_t>(k)] = {std::cos(2.0 * M_PI * k / rays),
                                      std::sin(2.0 * M_PI * k / rays)};
  return d;
}

RimTest rim_test(const cv::Mat& s, cv::Point2d c, const LightParticleParams& p, double dark,
                 const std::vector<cv::Point2d>& dirs) {
  RimTest out;
  double ic = 0.0;
  if (!sample(s, c.x, c.y, ic)) return out;
  const double span = ic - dark;
  if (span <= 1e-6) return out;
  const double level = ic - p.contrast * span;
  const double d = p.diameter_px;
  const double step = std::max(0.25, d / 40.0);
  const double r_in = 5.0 / 12.0 * p.core * d, r_max = p.rim_max * d, r_out = 0.85 * d;
  const bool back = p.lighting == Lighting::Back;
  std::vector<double> radii;
  std::vector<cv::Point2d> edge;
  double depth_sum = 0.0;
  // Rays that leave the image before finding the rim say nothing either way: the fractions are
  // of the rays that stay inside, and at least half of them must.
  int valleys = 0, missed = 0, outside = 0;
  const int max_missed = p.rays - static_cast<int>(std::ceil(p.min_ray_fraction * p.rays));
  for (int k = 0; k < p.rays; ++k) {
    if (missed > max_missed || 2 * outside > p.rays) return out;  // cannot pass any more
    const double cx = dirs[static_cast<std::size_t>(k)].x, cy = dirs[static_cast<std::size_t>(k)].y;
    double prev = ic, r_prev = 0.0, crossing = -1.0, rim_min = ic, after = -1.0;
    bool inside = true;
    for (double r = step; r <= (back ? r_out : r_max) + 1e-9; r += step) {
      double v = 0.0;
      if (!sample(s, c.x + r * cx, c.y + r * cy, v)) {
        inside = false;
        break;
      }
      if (crossing < 0.0 && r <= r_max && v < level)
        crossing = r_prev + (prev - level) / std::max(prev - v, 1e-9) * (r - r_prev);
      if (crossing >= 0.0) {
        if (r <= r_max && v < rim_min) {
          rim_min = v;
          after = v;
        } else {
          after = std::max(after, v);
        }
      }
      prev = v;
      r_prev = r;
    }
    if (!inside && crossing < 0.0 && r_prev < r_max) {  // left before the rim window's end
      ++outside;
      continue;
    }
    if (crossing < r_in) {
      ++missed;
      continue;
    }
    radii.push_back(crossing);
    edge.emplace_back(c.x + crossing * cx, c.y + crossing * cy);
    depth_sum += std::clamp((ic - rim_min) / span, 0.0, 1.0);
    if (after - rim_min >= p.valley_rise * span) ++valleys;
  }
  const int seen = p.rays - outside;
  const double fraction = static_cast<double>(radii.size()) / seen;
  if (fraction < p.min_ray_fraction) return out;
  if (back && valleys < p.min_valley_fraction * seen) return out;
  const double median = median_of(radii);
  std::vector<double> dev(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) dev[i] = std::abs(radii[i] - median);
  if (median_of(dev) > p.max_rim_spread * d) return out;
  // Kasa circle fit of the rim points, x² + y² + a x + b y + e = 0, to centre the particle:
  // the 3×3 normal equations, solved by Cramer's rule.
  double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sxz = 0, syz = 0, sz = 0;
  for (const auto& q : edge) {
    const double x = q.x - c.x, y = q.y - c.y, z = -(x * x + y * y);
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    sx += x;
    sy += y;
    sxz += x * z;
    syz += y * z;
    sz += z;
  }
  const double n = static_cast<double>(edge.size());
  const auto det3 = [](double a1, double b1, double c1, double a2, double b2, double c2, double a3,
                       double b3, double c3) {
    return a1 * (b2 * c3 - b3 * c2) - b1 * (a2 * c3 - a3 * c2) + c1 * (a2 * b3 - a3 * b2);
  };
  const double det = det3(sxx, sxy, sx, sxy, syy, sy, sx, sy, n);
  out.fitted_centre = c;
  if (std::abs(det) > 1e-12) {
    const double a = det3(sxz, sxy, sx, syz, syy, sy, sz, sy, n) / det;
    const double b = det3(sxx, sxz, sx, sxy, syz, sy, sx, sz, n) / det;
    out.fitted_centre = {c.x - a / 2.0, c.y - b / 2.0};
  }
  out.pass = true;
  out.rim_radius = median;
  out.score = fraction * depth_sum / static_cast<double>(radii.size());
  return out;
}

}  // namespace

LightLevels light_levels_otsu(const cv::Mat& grey, const cv::Mat& roi) {
  if (grey.empty() || grey.channels() != 1) throw Error("light levels", "expected a grey image");
  double mn = 0, mx = 0;
  cv::minMaxLoc(grey, &mn, &mx, nullptr, nullptr, roi);
  const double k = grey.depth() == CV_8U ? 1.0 : (mx > mn ? (mx - mn) / 255.0 : 1.0);
  const double off = grey.depth() == CV_8U ? 0.0 : mn;
  cv::Mat g8;
  if (grey.depth() == CV_8U)
    g8 = grey;
  else
    grey.convertTo(g8, CV_8U, 1.0 / k, -off / k);
  cv::Mat sel = g8;
  if (!roi.empty()) {
    std::vector<uchar> vals;
    for (int y = 0; y < g8.rows; ++y) {
      const uchar* gr = g8.ptr<uchar>(y);
      const uchar* rr = roi.ptr<uchar>(y);
      for (int x = 0; x < g8.cols; ++x)
        if (rr[x]) vals.push_back(gr[x]);
    }
    if (vals.empty()) throw Error("light levels", "the ROI mask selects no pixel");
    sel = cv::Mat(vals, true).reshape(1, 1);
  }
  cv::Mat bin;
  const double t8 = cv::threshold(sel, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double dark8 = cv::countNonZero(~bin) > 0 ? cv::mean(sel, ~bin)[0] : t8;
  return {off + dark8 * k, off + t8 * k};
}

std::vector<LightParticle> detect_light_particles(const cv::Mat& grey, const LightParticleParams& p,
                                                  const LightLevels& levels, const cv::Mat& roi) {
  LightParticleWorkspace ws;
  return detect_light_particles(grey, p, levels, roi, ws);
}

std::vector<LightParticle> detect_light_particles(const cv::Mat& grey, const LightParticleParams& p,
                                                  const LightLevels& levels, const cv::Mat& roi,
                                                  LightParticleWorkspace& ws,
                                                  const cv::Mat& candidates) {
  const double d = p.diameter_px;
  if (!(d >= 2.0)) throw Error("light particles", "particle diameter must be at least 2 px");
  if (p.rays < 8) throw Error("light particles", "at least 8 rays are needed");
  if (grey.empty() || grey.channels() != 1) throw Error("light particles", "expected a grey image");
  if (grey.type() == CV_32FC1)
    ws.f = grey;
  else
    grey.convertTo(ws.f, CV_32F);
  const cv::Mat& f = ws.f;
  // Two smoothings: a light one keeps the rim sharp for the ray test, a stronger one makes each
  // particle a single maximum for the candidate search.
  cv::Mat& s = ws.s;
  cv::Mat& c = ws.c;
  cv::Mat& dil = ws.dil;
  cv::GaussianBlur(f, s, cv::Size(), std::max(0.5, d / 16.0));
  cv::GaussianBlur(f, c, cv::Size(), std::max(0.8, d / 6.0));
  const int k = std::max(3, static_cast<int>(std::lround(d / 2.0)) | 1);
  cv::dilate(c, dil, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));

  const std::vector<cv::Point2d> dirs = ray_directions(p.rays);
  std::vector<LightParticle> found;
  for (int y = 0; y < c.rows; ++y) {
    const float* cr = c.ptr<float>(y);
    const float* dr = dil.ptr<float>(y);
    const uchar* rr = roi.empty() ? nullptr : roi.ptr<uchar>(y);
    for (int x = 0; x < c.cols; ++x) {
      if (cr[x] < dr[x] || cr[x] < levels.light || (rr && !rr[x])) continue;
      if (!candidates.empty() && !candidates.at<uchar>(y, x)) continue;
      // Sub-pixel peak (a parabola through the maximum and its neighbours in x and y): the rim
      // test is sensitive to a half-pixel offset on particles a few pixels across.
      cv::Point2d centre(x, y);
      if (x > 0 && x + 1 < c.cols) {
        const double a = cr[x - 1], b = cr[x], e = cr[x + 1], den = a - 2 * b + e;
        if (den < 0) centre.x += std::clamp(0.5 * (a - e) / den, -0.5, 0.5);
      }
      if (y > 0 && y + 1 < c.rows) {
        const double a = c.at<float>(y - 1, x), b = cr[x], e = c.at<float>(y + 1, x);
        const double den = a - 2 * b + e;
        if (den < 0) centre.y += std::clamp(0.5 * (a - e) / den, -0.5, 0.5);
      }
      RimTest t = rim_test(s, centre, p, levels.dark, dirs);
      if (!t.pass) continue;
      // Move to the centre of the rim circle while it stays inside the particle and passes.
      for (int it = 0; it < 2; ++it) {
        const cv::Point2d moved = t.fitted_centre;
        if (cv::norm(moved - centre) > 0.25 * d) break;
        const RimTest t2 = rim_test(s, moved, p, levels.dark, dirs);
        if (!t2.pass) break;
        centre = moved;
        t = t2;
      }
      found.push_back({centre, t.rim_radius, t.score, false});
    }
  }
  // Non-maximum suppression by score; ties broken by position so the result is deterministic.
  std::sort(found.begin(), found.end(), [](const LightParticle& a, const LightParticle& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.centre.y != b.centre.y) return a.centre.y < b.centre.y;
    return a.centre.x < b.centre.x;
  });
  std::vector<LightParticle> kept;
  const double sep2 = std::pow(p.min_separation * d, 2);
  for (const auto& q : found) {
    const bool clash = std::any_of(kept.begin(), kept.end(), [&](const LightParticle& o) {
      const cv::Point2d dv = q.centre - o.centre;
      return dv.dot(dv) < sep2;
    });
    if (!clash) kept.push_back(q);
  }
  // Isolation: how much of the surrounding annulus is light.
  const double r0 = 0.75 * d, r1 = 1.25 * d;
  for (auto& q : kept) {
    int light = 0, total = 0;
    const int x0 = std::max(0, static_cast<int>(std::floor(q.centre.x - r1)));
    const int x1 = std::min(f.cols - 1, static_cast<int>(std::ceil(q.centre.x + r1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(q.centre.y - r1)));
    const int y1 = std::min(f.rows - 1, static_cast<int>(std::ceil(q.centre.y + r1)));
    for (int y = y0; y <= y1; ++y) {
      const float* fr = f.ptr<float>(y);
      const double dy2 = (y - q.centre.y) * (y - q.centre.y);
      for (int x = x0; x <= x1; ++x) {
        const double rr2 = (x - q.centre.x) * (x - q.centre.x) + dy2;
        if (rr2 < r0 * r0 || rr2 > r1 * r1) continue;
        ++total;
        if (fr[x] > levels.light) ++light;
      }
    }
    q.isolated = total > 0 && light < p.isolated_max_light * total;
  }
  return kept;
}

}  // namespace gd::tracking
