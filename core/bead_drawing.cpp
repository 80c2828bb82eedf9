#include "core/bead_drawing.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "core/error.hpp"

namespace gd {

namespace {

// Pixel-integrated 1-D Gaussian weight of pixel [x − ½, x + ½] for sigma, centre 0.
double gauss_weight(double x, double sigma) {
  const double k = 1.0 / (sigma * std::sqrt(2.0)), norm = sigma * std::sqrt(M_PI / 2.0);
  return norm * (std::erf((x + 0.5) * k) - std::erf((x - 0.5) * k));
}

// The spot's centre relative to the bead's: towards the light in the image plane.
cv::Point2d highlight_centre(double d, const BeadLook& look, const Appearance& a) {
  const double n = std::hypot(a.light_x, a.light_y);
  if (n < 1e-12) return {0, 0};
  const double s = look.highlight_offset * d * std::sqrt(2.0) / n;
  return {s * a.light_x, s * a.light_y};
}

std::uint64_t splitmix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Appearance Appearance::front_light() {
  Appearance a;
  a.background = 12.0;
  a.bulk = {22.0, 0.7, 110.0, 0.18, 0.22};
  a.tracer = {205.0, 0.45, 40.0, 0.18, 0.25};
  a.droplet = {215.0, 0.45, 35.0, 0.18, 0.25};
  return a;
}

Appearance Appearance::back_light() {
  Appearance a;
  a.background = 210.0;
  a.wall = 30.0;
  a.light_x = 0.0, a.light_y = 0.0, a.light_z = 1.0;
  // shading 1 with the light along the view: body = level·n_z, bright core, dark rim.
  a.bulk = {150.0, 1.0, 0.0};
  a.tracer = {170.0, 1.0, 0.0};
  a.droplet = {25.0, 0.3, 0.0};
  return a;
}

Appearance Appearance::flat_discs() {
  Appearance a;
  a.background = 15.0;
  a.bulk = {0.0, 0.0, 35.0, 0.2, 0.3};
  a.tracer = {200.0};
  a.droplet = {215.0};
  return a;
}

BeadPixel bead_pixel(double dx, double dy, double d, const BeadLook& look, const Appearance& a) {
  BeadPixel p;
  const double r = d / 2.0, rho = std::hypot(dx, dy);
  const double ramp = a.edge_ramp_px;
  p.alpha = static_cast<float>(ramp > 0 ? std::clamp(0.5 - (rho - r) / ramp, 0.0, 1.0)
                                        : (rho < r ? 1.0 : 0.0));
  double body = look.level;
  if (look.shading > 0) {
    // The sphere's normal under the pixel (at the rim beyond the outline).
    const double q = std::min(rho / r, 1.0);
    const double nx = rho > 0 ? dx / rho * q : 0, ny = rho > 0 ? dy / rho * q : 0;
    const double nz = std::sqrt(std::max(0.0, 1.0 - q * q));
    const double ln =
        std::sqrt(a.light_x * a.light_x + a.light_y * a.light_y + a.light_z * a.light_z);
    const double lambert = std::max(0.0, (nx * a.light_x + ny * a.light_y + nz * a.light_z) / ln);
    body *= (1.0 - look.shading) + look.shading * lambert;
  }
  p.body = static_cast<float>(body);
  if (look.highlight > 0) {
    const cv::Point2d h = highlight_centre(d, look, a);
    const double sigma = look.highlight_size * d / 4.0;
    p.highlight = static_cast<float>(look.highlight * gauss_weight(dx - h.x, sigma) *
                                     gauss_weight(dy - h.y, sigma));
  }
  return p;
}

void splat_gaussian(cv::Mat& img, cv::Point2d c, double d, double peak) {
  // I(x, y) = peak * exp(-8 r^2 / d^2), i.e. sigma = d / 4; each pixel gets its area average.
  const double sigma = d / 4.0;
  const int reach = static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(c.x)) - reach);
  const int x1 = std::min(img.cols - 1, static_cast<int>(std::floor(c.x)) + reach);
  const int y0 = std::max(0, static_cast<int>(std::floor(c.y)) - reach);
  const int y1 = std::min(img.rows - 1, static_cast<int>(std::floor(c.y)) + reach);
  if (x0 > x1 || y0 > y1) return;
  double wx[64], wy[64];
  const int nx = std::min(64, x1 - x0 + 1), ny = std::min(64, y1 - y0 + 1);
  // Pixel i covers [i - 0.5, i + 0.5] (pixel centres at integer coordinates).
  for (int i = 0; i < nx; ++i) wx[i] = gauss_weight(x0 + i - c.x, sigma);
  for (int j = 0; j < ny; ++j) wy[j] = gauss_weight(y0 + j - c.y, sigma);
  for (int j = 0; j < ny; ++j) {
    double* row = img.ptr<double>(y0 + j);
    for (int i = 0; i < nx; ++i) row[x0 + i] += peak * wx[i] * wy[j];
  }
}

void draw_bead_max(cv::Mat& img, cv::Point2d c, double d, const BeadLook& look,
                   const Appearance& a) {
  if (img.type() != CV_64FC1) throw Error("draw_bead_max", "expected a CV_64F image");
  if (look.level > 0) {
    const double r = d / 2.0, ramp = a.edge_ramp_px;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x - r - ramp)));
    const int x1 = std::min(img.cols - 1, static_cast<int>(std::ceil(c.x + r + ramp)));
    const int y0 = std::max(0, static_cast<int>(std::floor(c.y - r - ramp)));
    const int y1 = std::min(img.rows - 1, static_cast<int>(std::ceil(c.y + r + ramp)));
    for (int y = y0; y <= y1; ++y) {
      double* row = img.ptr<double>(y);
      for (int x = x0; x <= x1; ++x) {
        const BeadPixel p = bead_pixel(x - c.x, y - c.y, d, {look.level, look.shading}, a);
        row[x] = std::max(row[x], static_cast<double>(p.body) * p.alpha);
      }
    }
  }
  if (look.highlight > 0)
    splat_gaussian(img, c + highlight_centre(d, look, a), look.highlight_size * d, look.highlight);
}

BeadSprites::BeadSprites(double d, const BeadLook& look, const Appearance& a) {
  if (!(d > 0)) throw Error("bead sprites", "bead diameter must be positive");
  reach_ = static_cast<int>(std::ceil(d / 2.0 + a.edge_ramp_px / 2.0)) + 1;
  side_ = 2 * reach_ + 1;
  const std::size_t n = static_cast<std::size_t>(side_) * side_;
  value_.resize(n * kPhases * kPhases);
  alpha_.resize(n * kPhases * kPhases);
  for (int py = 0; py < kPhases; ++py)
    for (int px = 0; px < kPhases; ++px) {
      float* v = &value_[(static_cast<std::size_t>(py) * kPhases + px) * n];
      float* al = &alpha_[(static_cast<std::size_t>(py) * kPhases + px) * n];
      const double fx = static_cast<double>(px) / kPhases, fy = static_cast<double>(py) / kPhases;
      for (int j = 0; j < side_; ++j)
        for (int i = 0; i < side_; ++i) {
          const BeadPixel p = bead_pixel(i - reach_ - fx, j - reach_ - fy, d, look, a);
          v[j * side_ + i] = p.body + p.highlight;
          al[j * side_ + i] = p.alpha;
        }
    }
}

const float* BeadSprites::value(int px, int py) const {
  return &value_[(static_cast<std::size_t>(py) * kPhases + px) * side_ * side_];
}
const float* BeadSprites::alpha(int px, int py) const {
  return &alpha_[(static_cast<std::size_t>(py) * kPhases + px) * side_ * side_];
}

namespace {
// Integer pixel of the centre and its nearest 1/16 px phase.
inline void split_centre(double c, int& base, int& phase) {
  const double f = std::floor(c);
  base = static_cast<int>(f);
  phase = static_cast<int>((c - f) * BeadSprites::kPhases + 0.5);
  if (phase == BeadSprites::kPhases) {
    phase = 0;
    ++base;
  }
}
}  // namespace

namespace {
// The "over" blend of sprite rows; N > 0 fixes the row length at compile time (unrolled).
template <int N>
void blend_rows(cv::Mat& img, const float* v, const float* al, int side, int y0, int y1, int by,
                int reach, int bx, int x0, int x1) {
  for (int y = y0; y <= y1; ++y) {
    float* row = img.ptr<float>(y);
    const int j = (y - by + reach) * side;
    if (N > 0 && x0 == bx - reach && x1 == bx + reach) {
      float* r = row + x0;
      const float* vr = v + j;
      const float* ar = al + j;
      for (int i = 0; i < N; ++i) r[i] += ar[i] * (vr[i] - r[i]);
      continue;
    }
    const float* vr = v + j - bx + reach;
    const float* ar = al + j - bx + reach;
    for (int x = x0; x <= x1; ++x) row[x] += ar[x] * (vr[x] - row[x]);
  }
}
}  // namespace

void BeadSprites::draw_over(cv::Mat& img, cv::Point2d c, int row0, int row1) const {
  int bx, by, phx, phy;
  split_centre(c.x, bx, phx);
  split_centre(c.y, by, phy);
  const float* v = value(phx, phy);
  const float* al = alpha(phx, phy);
  const int y0 = std::max(row0, by - reach_), y1 = std::min(row1 - 1, by + reach_);
  const int x0 = std::max(0, bx - reach_), x1 = std::min(img.cols - 1, bx + reach_);
  switch (side_) {
    case 7:
      return blend_rows<7>(img, v, al, side_, y0, y1, by, reach_, bx, x0, x1);
    case 9:
      return blend_rows<9>(img, v, al, side_, y0, y1, by, reach_, bx, x0, x1);
    case 11:
      return blend_rows<11>(img, v, al, side_, y0, y1, by, reach_, bx, x0, x1);
    case 13:
      return blend_rows<13>(img, v, al, side_, y0, y1, by, reach_, bx, x0, x1);
    default:
      return blend_rows<0>(img, v, al, side_, y0, y1, by, reach_, bx, x0, x1);
  }
}

void BeadSprites::mark_ids(cv::Mat& ids, cv::Point2d c, int row0, int row1, std::int32_t id) const {
  int bx, by, phx, phy;
  split_centre(c.x, bx, phx);
  split_centre(c.y, by, phy);
  const float* al = alpha(phx, phy);
  const int y0 = std::max(row0, by - reach_), y1 = std::min(row1 - 1, by + reach_);
  const int x0 = std::max(0, bx - reach_), x1 = std::min(ids.cols - 1, bx + reach_);
  for (int y = y0; y <= y1; ++y) {
    std::int32_t* row = ids.ptr<std::int32_t>(y);
    const float* ar = al + (y - by + reach_) * side_ - bx + reach_;
    for (int x = x0; x <= x1; ++x)
      if (ar[x] >= 0.5f) row[x] = id;
  }
}

namespace {

// One row of the sensor: gain, noise, quantisation. Split into simple loops the compiler can
// vectorise (the noise hash is per pixel).
template <class In, class Out>
void expose_row(const In* in, Out* out, int w, float gain0, float gain_dx, std::uint64_t key,
                float nscale, float scale, float* buf) {
  if (nscale > 0) {
    for (int x = 0; x < w; ++x) {
      const std::uint64_t r = splitmix(key + static_cast<std::uint64_t>(x));
      const std::uint32_t a =
          static_cast<std::uint32_t>(r & 0xffff) + static_cast<std::uint32_t>((r >> 16) & 0xffff) +
          static_cast<std::uint32_t>((r >> 32) & 0xffff) + static_cast<std::uint32_t>(r >> 48);
      buf[x] = (static_cast<float>(a) - 2.0f * 65535.0f) * nscale;
    }
  } else {
    for (int x = 0; x < w; ++x) buf[x] = 0.0f;
  }
  const float hi = scale > 1 ? 65535.0f : 255.0f;
  for (int x = 0; x < w; ++x) {
    const float v =
        (static_cast<float>(in[x]) * (gain0 + gain_dx * static_cast<float>(x)) + buf[x]) * scale;
    // Round half away from zero is irrelevant here: v ≥ 0 after the clamp.
    out[x] = static_cast<Out>(std::min(hi, std::max(0.0f, v)) + 0.5f);
  }
}

}  // namespace

cv::Mat expose(const cv::Mat& in, const SensorModel& s, std::uint64_t frame) {
  cv::Mat out;
  expose(in, s, frame, out);
  return out;
}

void expose(const cv::Mat& in, const SensorModel& s, std::uint64_t frame, cv::Mat& out) {
  if (in.type() != CV_32FC1 && in.type() != CV_64FC1)
    throw Error("expose", "expected a CV_32F or CV_64F exposure");
  if (s.depth != CV_8U && s.depth != CV_16U) throw Error("expose", "depth must be 8 or 16 bit");
  const int w = in.cols, h = in.rows;
  out.create(in.size(), s.depth);
  // Gain along the gradient direction, u in [0, 1] over the image's extent along it.
  const double th = s.gradient_angle_deg * M_PI / 180.0, cx = std::cos(th), cy = std::sin(th);
  const double lo = std::min(0.0, cx * w) + std::min(0.0, cy * h);
  const double span = std::abs(cx * w) + std::abs(cy * h);
  const double g0 = 1.0 - 0.5 * s.gradient - s.gradient * lo / span;
  const double gx = s.gradient * cx / span, gy = s.gradient * cy / span;
  const float scale = s.depth == CV_16U ? 257.0f : 1.0f;
  // Irwin–Hall sum of four 16-bit uniforms: variance 4/12, scaled to unit variance.
  const float nscale = static_cast<float>(s.noise_sigma * std::sqrt(3.0) / 65536.0);
  const std::uint64_t key = splitmix(s.seed ^ splitmix(frame + 0x5851f42d4c957f2dULL));
#pragma omp parallel
  {
    std::vector<float> buf(static_cast<std::size_t>(w));
#pragma omp for schedule(static)
    for (int y = 0; y < h; ++y) {
      const float gain0 = static_cast<float>(g0 + gx * 0.5 + gy * (y + 0.5));
      const float gdx = static_cast<float>(gx);
      const std::uint64_t k = key + static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(w);
      const bool f32 = in.type() == CV_32FC1;
      if (s.depth == CV_16U) {
        auto* o = out.ptr<std::uint16_t>(y);
        if (f32)
          expose_row(in.ptr<float>(y), o, w, gain0, gdx, k, nscale, scale, buf.data());
        else
          expose_row(in.ptr<double>(y), o, w, gain0, gdx, k, nscale, scale, buf.data());
      } else {
        auto* o = out.ptr<std::uint8_t>(y);
        if (f32)
          expose_row(in.ptr<float>(y), o, w, gain0, gdx, k, nscale, scale, buf.data());
        else
          expose_row(in.ptr<double>(y), o, w, gain0, gdx, k, nscale, scale, buf.data());
      }
    }
  }
}

}  // namespace gd
