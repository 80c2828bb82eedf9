#include "piv/multipass.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "piv/correlation_uncertainty.hpp"
#include "piv/field_resample.hpp"
#include "piv/nan_fill.hpp"
#include "piv/vector_filters.hpp"

namespace gd::piv {

namespace {

constexpr double kNaN = VectorField::kNaN;

const char* name(CorrelationMode m) {
  return m == CorrelationMode::Linear ? "linear" : "circular";
}
const char* name(SubpixelMethod m) {
  switch (m) {
    case SubpixelMethod::Gaussian:
      return "gaussian";
    case SubpixelMethod::Parabolic:
      return "parabolic";
    case SubpixelMethod::Centroid:
      return "centroid";
    case SubpixelMethod::None:
      return "none";
  }
  return "?";
}
const char* name(ImageInterpolation m) {
  return m == ImageInterpolation::Bilinear   ? "bilinear"
         : m == ImageInterpolation::BSpline5 ? "bspline5"
                                             : "bspline";
}

cv::Mat to_float(const cv::Mat& m, const char* which, cv::Size size) {
  if (m.empty() || m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U))
    throw Error(which, "PIV needs 8- or 16-bit grey frames");
  if (m.size() != size)
    throw Error(which, "frame is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                           " px, expected " + std::to_string(size.width) + "x" +
                           std::to_string(size.height));
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return f;
}

// Fills the missing entries, and any left after that (no present vector at all) with 0.
void fill_or_zero(int nx, int ny, std::vector<double>& u, std::vector<double>& v,
                  const std::vector<char>& frozen) {
  fill_missing(nx, ny, u, v, frozen);
  for (std::size_t k = 0; k < u.size(); ++k)
    if (std::isnan(u[k]) || std::isnan(v[k])) u[k] = v[k] = 0.0;
}

// The mean of `dense` (CV_32F) over each window of `g`, in double: per row of windows, the
// column sums over the band's rows, then each window's w column sums. About w·W adds per row of
// windows: cheaper than an integral image of the frame (cv::integral's 32F→64F path was 14 % of
// a Demo3 run).
void window_means(const cv::Mat& dense, const WindowGrid& g, std::vector<double>& out,
                  int threads) {
  const int w = g.size;
  const double inv = 1.0 / (static_cast<double>(w) * w);
  out.assign(g.count(), 0.0);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    std::vector<double> col;
#pragma omp for schedule(static)
    for (int j = 0; j < g.ny; ++j) {
      const int y0 = g.y0(j);
      const int x_lo = g.x0(0), x_hi = g.x0(g.nx - 1) + w;
      col.assign(static_cast<std::size_t>(x_hi - x_lo), 0.0);
      for (int y = y0; y < y0 + w; ++y) {
        const float* row = dense.ptr<float>(y) + x_lo;
        for (int x = 0; x < x_hi - x_lo; ++x) col[static_cast<std::size_t>(x)] += row[x];
      }
      for (int i = 0; i < g.nx; ++i) {
        const int a = g.x0(i) - x_lo;
        double sum = 0;
        for (int x = a; x < a + w; ++x) sum += col[static_cast<std::size_t>(x)];
        out[g.nx * static_cast<std::size_t>(j) + i] = sum * inv;
      }
    }
  }
}

}  // namespace

struct PivEngine::PassOutput {
  std::vector<double> u, v, snr, peak, su, sv;
  std::vector<VectorFlag> flag;
};

PivSettings deformation_settings() {
  PivSettings s;
  s.deform = true;
  s.cubic_predictor = true;
  s.window_mean_predictor = true;
  s.refine = 1;
  s.deform_interpolation = ImageInterpolation::BSpline5;
  s.predictor_interpolation = ImageInterpolation::Bilinear;
  s.predictor_correlation = CorrelationMode::Circular;
  s.pass_global = 0;
  s.pass_local = 0;
  s.pass_normalized_median = 3.0;
  s.post.global = 0;
  s.no_signal_contrast = 0.2;
  return s;
}

void apply_matpiv_filters(PivSettings& s) {
  const PivSettings m;
  s.pass_global = m.pass_global;
  s.pass_local = m.pass_local;
  s.pass_normalized_median = m.pass_normalized_median;
  s.post.global = m.post.global;
}

void validate(const PivSettings& s) {
  if (s.windows.empty()) throw Error("--windows", "give at least one window size");
  for (int w : s.windows)
    if (w < 8) throw Error("--windows", "windows must be at least 8 px, got " + std::to_string(w));
  if (!(s.overlap >= 0.0 && s.overlap < 1.0))
    throw Error("--overlap", "must be at least 0 and below 1, got " + std::to_string(s.overlap));
  if (s.threads < 0) throw Error("--threads", "must be 0 (automatic) or positive");
  if (s.refine < 0 || s.refine > 10) throw Error("--refine", "must be 0 to 10");
  if (!(s.no_signal_contrast >= 0.0 && s.no_signal_contrast < 1.0))
    throw Error("--no-signal", "must be at least 0 and below 1");
  const PostFilterSettings& p = s.post;
  for (double t : {p.snr, p.peak, p.global, p.local_median, p.normalized_median, p.nm_epsilon,
                   s.pass_global, s.pass_local, s.pass_normalized_median})
    if (!(t >= 0.0) || !std::isfinite(t))
      throw Error("filters", "thresholds must be finite and >= 0");
}

PivEngine::PivEngine(cv::Size frame_size, PivSettings settings, cv::Mat mask, cv::Rect roi)
    : size_(frame_size), s_(std::move(settings)), roi_(roi) {
  validate(s_);
  if (roi_.area() == 0) roi_ = cv::Rect(0, 0, size_.width, size_.height);
  if ((roi_ & cv::Rect(0, 0, size_.width, size_.height)) != roi_)
    throw Error("--roi", "region is not inside the frame");
  if (!mask.empty() && (mask.size() != size_ || mask.type() != CV_8U))
    throw Error("mask", "mask must be an 8-bit image of the frame size");
  threads_ = s_.threads > 0 ? s_.threads : std::max(1, omp_get_max_threads());
  std::vector<int> schedule = s_.windows;
  if (s_.deform) schedule.insert(schedule.end(), s_.refine, s_.windows.back());
  for (int w : schedule) {
    grids_.push_back(make_grid(roi_, w, s_.overlap));
    const WindowGrid& g = grids_.back();
    std::vector<char> m(g.count(), 0);
    if (!mask.empty())
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          // MATPIV tests the pixel IN(jj + N/2, ii + M/2): 0-based (y0 + N/2, x0 + N/2).
          m[static_cast<std::size_t>(j) * g.nx + i] =
              mask.at<std::uint8_t>(g.y0(j) + w / 2, g.x0(i) + w / 2) != 0;
    masked_.push_back(std::move(m));
  }
  for (std::size_t p = 0; p < grids_.size(); ++p) {
    const auto key = std::make_pair(grids_[p].size, mode_of(static_cast<int>(p)));
    if (!correlators_.count(key))
      correlators_[key] = std::make_unique<FftCorrelator>(key.first, key.second);
  }
}

CorrelationMode PivEngine::mode_of(int pass) const {
  const bool last = pass + 1 == static_cast<int>(grids_.size());
  return s_.deform && pass > 0 && !last ? s_.predictor_correlation : s_.correlation;
}

PivEngine::~PivEngine() = default;

nlohmann::json PivEngine::describe() const {
  nlohmann::json j;
  j["windows_px"] = s_.windows;
  j["overlap"] = s_.overlap;
  j["step_px"] = final_grid().step;
  j["correlation"] = name(s_.correlation);
  j["fft_size_px"] =
      correlators_.at({final_grid().size, mode_of(static_cast<int>(grids_.size()) - 1)})->padded();
  j["subpixel"] = name(s_.subpixel);
  j["overlap_weight_correction"] = s_.overlap_weight_correction;
  j["offset"] = s_.deform ? "symmetric window deformation" : "integer offset of window B (MATPIV)";
  if (s_.deform) {
    j["deform_interpolation"] = name(s_.deform_interpolation);
    j["deform_interpolation_before_last"] = name(s_.predictor_interpolation);
    j["deform_correlation_before_last"] = name(s_.predictor_correlation);
    j["deform_predictor"] = s_.cubic_predictor ? "cubic" : "bilinear";
    j["deform_refine_passes"] = s_.refine;
    j["predictor_at_vector"] = s_.window_mean_predictor ? "window mean" : "window centre";
  }
  j["between_passes"] = {{"global_sigma", s_.pass_global},
                         {"local_median_sigma", s_.pass_local},
                         {"normalized_median", s_.pass_normalized_median}};
  j["post_filters"] = {{"snr_min", s_.post.snr},
                       {"peak_min", s_.post.peak},
                       {"global_sigma", s_.post.global},
                       {"local_median_sigma", s_.post.local_median},
                       {"normalized_median", s_.post.normalized_median},
                       {"normalized_median_epsilon_px", s_.post.nm_epsilon},
                       {"replace", s_.post.replace}};
  j["no_signal_contrast"] = s_.no_signal_contrast;
  j["roi_px"] = {roi_.x, roi_.y, roi_.width, roi_.height};
  return j;
}

void PivEngine::run_pass(int pass, const cv::Mat& a, const cv::Mat& b,
                         const std::vector<int>& off_x, const std::vector<int>& off_y,
                         const std::vector<double>& pred_x, const std::vector<double>& pred_y,
                         const std::vector<char>& no_signal, PassOutput& out) const {
  const WindowGrid& g = grids_[pass];
  const FftCorrelator& corr = *correlators_.at({g.size, mode_of(pass)});
  const bool last = pass + 1 == static_cast<int>(grids_.size());
  const std::vector<char>& masked = masked_[pass];
  PeakOptions po;
  po.subpixel = (last || s_.deform) ? s_.subpixel : SubpixelMethod::None;
  po.overlap_weight_correction = s_.overlap_weight_correction;
  po.want_snr = last;
  const std::size_t n = g.count();
  out.u.assign(n, kNaN);
  out.v.assign(n, kNaN);
  out.snr.assign(n, kNaN);
  out.peak.assign(n, kNaN);
  out.su.assign(n, kNaN);
  out.sv.assign(n, kNaN);
  out.flag.assign(n, VectorFlag::Failed);
  const int max_x = size_.width - g.size, max_y = size_.height - g.size;
  const long count = static_cast<long>(n);
#pragma omp parallel num_threads(threads_)
  {
    FftCorrelator::Workspace ws = corr.workspace();
    // Dynamic chunks: on a shared machine a descheduled thread does not hold back the pass.
    // Each vector is computed alone, so the schedule cannot change a result.
#pragma omp for schedule(dynamic, 16)
    for (long k = 0; k < count; ++k) {
      if (masked[k]) {
        out.flag[k] = VectorFlag::Masked;
        continue;
      }
      if (last && !no_signal.empty() && no_signal[k]) {
        out.flag[k] = VectorFlag::NoSignal;
        continue;
      }
      const int i = static_cast<int>(k % g.nx), j = static_cast<int>(k / g.nx);
      const int xa = g.x0(i), ya = g.y0(j);
      int xb = xa, yb = ya;
      if (!s_.deform) {
        // MATPIV clamps the offset window B to the image.
        xb = std::clamp(xa + off_x[k], 0, max_x);
        yb = std::clamp(ya + off_y[k], 0, max_y);
      }
      const double sa = corr.load(ws, 0, a, xa, ya);
      const double sb = corr.load(ws, 1, b, xb, yb);
      if (sa == 0.0 || sb == 0.0) continue;  // blank window: Failed
      corr.correlate(ws, sa, sb);
      const CorrelationPeak pk = find_peak(corr, ws, po);
      if (!pk.found) continue;
      out.u[k] = (s_.deform ? pred_x[k] : xb - xa) + pk.dx;
      out.v[k] = (s_.deform ? pred_y[k] : yb - ya) + pk.dy;
      out.snr[k] = pk.snr;
      out.peak[k] = pk.height;
      if (last) {
        const cv::Point2d sig = correlation_uncertainty(a, b, xa, ya, xb, yb, g.size, pk.ix, pk.iy);
        out.su[k] = sig.x;
        out.sv[k] = sig.y;
      }
      out.flag[k] = VectorFlag::Valid;
    }
  }
}

std::vector<char> PivEngine::blank_windows(const cv::Mat& a, const cv::Mat& b) const {
  if (!(s_.no_signal_contrast > 0.0)) return {};
  const WindowGrid& g = final_grid();
  const std::vector<char>& masked = masked_.back();
  // Window standard deviations from integral images of the (undeformed) frames, smoothed
  // first by a Gaussian of 1 px: that takes sensor noise down to about a quarter while a
  // particle image of 2-3 px keeps most of its contrast, so a noisy blank region stays apart
  // from a textured one (at noise 6 on unsmoothed frames a fifth of the blank windows passed).
  const auto window_std = [&](const cv::Mat& raw) {
    cv::Mat img, sum, sq;
    cv::GaussianBlur(raw, img, cv::Size(0, 0), 1.0);
    cv::integral(img, sum, sq, CV_64F, CV_64F);
    std::vector<double> sd(g.count(), 0.0);
    const double n = static_cast<double>(g.size) * g.size;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const int x0 = g.x0(i), y0 = g.y0(j), x1 = x0 + g.size, y1 = y0 + g.size;
        const double s = sum.at<double>(y1, x1) - sum.at<double>(y0, x1) - sum.at<double>(y1, x0) +
                         sum.at<double>(y0, x0);
        const double q = sq.at<double>(y1, x1) - sq.at<double>(y0, x1) - sq.at<double>(y1, x0) +
                         sq.at<double>(y0, x0);
        sd[static_cast<std::size_t>(j) * g.nx + i] = std::sqrt(std::max(0.0, (q - s * s / n) / n));
      }
    return sd;
  };
  const std::vector<double> sa = window_std(a), sb = window_std(b);
  std::vector<double> all;
  for (std::size_t k = 0; k < sa.size(); ++k)
    if (!masked[k]) all.push_back(std::max(sa[k], sb[k]));
  std::vector<char> out(sa.size(), 0);
  if (all.empty()) return out;
  auto mid = all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2);
  std::nth_element(all.begin(), mid, all.end());
  const double level = s_.no_signal_contrast * *mid;
  for (std::size_t k = 0; k < sa.size(); ++k) out[k] = !masked[k] && sa[k] < level && sb[k] < level;
  return out;
}

VectorField PivEngine::process(const cv::Mat& a8, const cv::Mat& b8) const {
  const cv::Mat a0 = to_float(a8, "frame A", size_), b0 = to_float(b8, "frame B", size_);
  const std::vector<char> no_signal = blank_windows(a0, b0);
  const int passes = static_cast<int>(grids_.size());
  std::vector<int> off_x(grids_[0].count(), 0), off_y(grids_[0].count(), 0);
  std::vector<double> pred_x(grids_[0].count(), 0.0), pred_y(grids_[0].count(), 0.0);
  cv::Mat a = a0, b = b0;
  // B-spline coefficients per interpolation, made when a pass first needs them.
  std::map<ImageInterpolation, std::pair<cv::Mat, cv::Mat>> coefs;
  auto source = [&](ImageInterpolation interp) -> const std::pair<cv::Mat, cv::Mat>& {
    auto it = coefs.find(interp);
    if (it != coefs.end()) return it->second;
    if (interp == ImageInterpolation::Bilinear) return coefs[interp] = {a0, b0};
    return coefs[interp] = {bspline_coefficients(a0, threads_, interp),
                            bspline_coefficients(b0, threads_, interp)};
  };
  PassOutput out;
  for (int p = 0; p < passes; ++p) {
    run_pass(p, a, b, off_x, off_y, pred_x, pred_y, no_signal, out);
    if (p + 1 == passes) break;
    const WindowGrid& g = grids_[p];
    const WindowGrid& next = grids_[p + 1];
    // Validation between passes (multipassx: globfilt 3, localfilt median 3x3, naninterp).
    std::vector<double> u = out.u, v = out.v;
    if (s_.pass_global > 0) remove(global_outliers(u, v, s_.pass_global), u, v);
    if (s_.pass_local > 0) remove(local_median_outliers(g.nx, g.ny, u, v, s_.pass_local), u, v);
    if (s_.pass_normalized_median > 0)
      remove(normalized_median_outliers(g.nx, g.ny, u, v, s_.pass_normalized_median,
                                        s_.post.nm_epsilon),
             u, v);
    fill_missing(g.nx, g.ny, u, v, masked_[p]);
    const std::size_t nn = next.count();
    if (!s_.deform) {
      // multipassx: datax = floor(datax), interp2 to the next grid, naninterp, round.
      for (std::size_t k = 0; k < u.size(); ++k) {
        u[k] = std::floor(u[k]);
        v[k] = std::floor(v[k]);
      }
      const GridSampler sampler(g, u, v);
      std::vector<double> nu(nn), nv(nn);
      for (int j = 0; j < next.ny; ++j)
        for (int i = 0; i < next.nx; ++i) {
          const cv::Point2d d = sampler.at(next.cx(i), next.cy(j));
          nu[next.nx * static_cast<std::size_t>(j) + i] = d.x;
          nv[next.nx * static_cast<std::size_t>(j) + i] = d.y;
        }
      fill_or_zero(next.nx, next.ny, nu, nv, masked_[p + 1]);
      off_x.resize(nn);
      off_y.resize(nn);
      for (std::size_t k = 0; k < nn; ++k) {
        off_x[k] = static_cast<int>(std::lround(nu[k]));
        off_y[k] = static_cast<int>(std::lround(nv[k]));
      }
    } else {
      // The predictor everywhere (masked vectors filled too, so the dense field is smooth).
      fill_or_zero(g.nx, g.ny, u, v, {});
      pred_x.resize(nn);
      pred_y.resize(nn);
      cv::Mat dx, dy;
      auto predict = [&](const auto& field) {
        for (int j = 0; j < next.ny; ++j)
          for (int i = 0; i < next.nx; ++i) {
            const cv::Point2d d = field.at(next.cx(i), next.cy(j));
            pred_x[next.nx * static_cast<std::size_t>(j) + i] = d.x;
            pred_y[next.nx * static_cast<std::size_t>(j) + i] = d.y;
          }
      };
      if (s_.cubic_predictor) {
        const CubicGridField field(g, u, v);
        predict(field);
        field.dense(size_, dx, dy, threads_);
      } else {
        const GridSampler field(g, u, v);
        predict(field);
        field.dense(size_, dx, dy);
      }
      if (s_.window_mean_predictor) {
        // The correlation of the deformed windows measures the window mean of what the
        // predictor left; adding the predictor's own window mean (not its value at the centre)
        // makes the vector the window mean of the displacement, the quantity a PIV vector
        // stands for, without the curvature term (N²/24)∇²u the centre value leaves in vortex
        // cores and rings (docs/piv.md, "Where the accuracy went").
        window_means(dx, next, pred_x, threads_);
        window_means(dy, next, pred_y, threads_);
      }
      const ImageInterpolation interp =
          p + 2 == passes ? s_.deform_interpolation : s_.predictor_interpolation;
      const auto& src = source(interp);
      a = deform_half(src.first, dx, dy, -1.0, interp, threads_);
      b = deform_half(src.second, dx, dy, +1.0, interp, threads_);
    }
  }
  const WindowGrid& g = final_grid();
  VectorField f(g.xs(), g.ys());
  post_process(out, f);
  return f;
}

void PivEngine::post_process(PassOutput& out, VectorField& f) const {
  const WindowGrid& g = final_grid();
  const PostFilterSettings& p = s_.post;
  const std::size_t n = g.count();
  std::vector<double> u = out.u, v = out.v;
  for (std::size_t k = 0; k < n; ++k) {
    if (out.flag[k] != VectorFlag::Valid) continue;
    if ((p.snr > 0 && !(out.snr[k] >= p.snr)) || (p.peak > 0 && !(out.peak[k] >= p.peak)))
      u[k] = v[k] = kNaN;
  }
  if (p.global > 0) remove(global_outliers(u, v, p.global), u, v);
  if (p.local_median > 0) remove(local_median_outliers(g.nx, g.ny, u, v, p.local_median), u, v);
  if (p.normalized_median > 0)
    remove(normalized_median_outliers(g.nx, g.ny, u, v, p.normalized_median, p.nm_epsilon), u, v);
  std::vector<char> missing(n, 0), excluded = masked_.back();
  for (std::size_t k = 0; k < n; ++k) {
    const bool none = out.flag[k] == VectorFlag::Masked || out.flag[k] == VectorFlag::NoSignal;
    missing[k] = !none && std::isnan(u[k]);
    if (out.flag[k] == VectorFlag::NoSignal) excluded[k] = 1;
  }
  if (p.replace) fill_missing(g.nx, g.ny, u, v, excluded);
  for (std::size_t k = 0; k < n; ++k) {
    f.snr[k] = out.snr[k];
    f.peak[k] = out.peak[k];
    if (out.flag[k] == VectorFlag::Masked || out.flag[k] == VectorFlag::NoSignal) {
      f.flag[k] = out.flag[k];
    } else if (!missing[k]) {
      f.flag[k] = VectorFlag::Valid;
      f.u_sigma[k] = out.su[k];
      f.v_sigma[k] = out.sv[k];
      f.u[k] = u[k];
      f.v[k] = v[k];
    } else if (!std::isnan(u[k]) && !std::isnan(v[k])) {
      f.flag[k] = VectorFlag::Replaced;
      f.u[k] = u[k];
      f.v[k] = v[k];
    } else {
      f.flag[k] = VectorFlag::Failed;
    }
  }
}

}  // namespace gd::piv
