#include "piv/field_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/gnuplot.hpp"

namespace gd::piv {

namespace {

// Viridis, 5 stops: the same map in the pictures and in gnuplot's colour bar.
constexpr std::array<std::array<double, 3>, 5> kStops{
    {{68, 1, 84}, {59, 82, 139}, {33, 144, 141}, {93, 201, 99}, {253, 231, 37}}};

cv::Vec3d colour_rgb(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (kStops.size() - 1);
  const int i = std::min(static_cast<int>(t), static_cast<int>(kStops.size()) - 2);
  const double w = t - i;
  cv::Vec3d c;
  for (int q = 0; q < 3; ++q) c[q] = (1 - w) * kStops[i][q] + w * kStops[i + 1][q];
  return c;
}

cv::Mat grey8(const cv::Mat& frame) {
  if (frame.depth() == CV_8U) return frame;
  cv::Mat g;
  frame.convertTo(g, CV_8U, 1.0 / 257.0);
  return g;
}

// Bilinear speed between vector centres; NaN where a corner has no value.
double speed_at(const VectorField& f, const std::vector<double>& s, double x, double y) {
  const int nx = f.nx(), ny = f.ny();
  if (nx < 1 || ny < 1) return std::nan("");
  const double sx = nx > 1 ? (f.x[nx - 1] - f.x[0]) / (nx - 1) : 1.0;
  const double sy = ny > 1 ? (f.y[ny - 1] - f.y[0]) / (ny - 1) : 1.0;
  const double fx = (x - f.x[0]) / sx, fy = (y - f.y[0]) / sy;
  if (fx < -0.5 || fy < -0.5 || fx > nx - 0.5 || fy > ny - 0.5) return std::nan("");
  const double cx = std::clamp(fx, 0.0, nx - 1.0), cy = std::clamp(fy, 0.0, ny - 1.0);
  const int i0 = std::min(static_cast<int>(cx), std::max(0, nx - 2));
  const int j0 = std::min(static_cast<int>(cy), std::max(0, ny - 2));
  const double wx = nx > 1 ? cx - i0 : 0.0, wy = ny > 1 ? cy - j0 : 0.0;
  double acc = 0, wsum = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const int i = std::min(i0 + a, nx - 1), j = std::min(j0 + b, ny - 1);
      const double w = (a ? wx : 1 - wx) * (b ? wy : 1 - wy);
      const double v = s[f.index(i, j)];
      if (w <= 0) continue;
      if (std::isnan(v)) return std::nan("");
      acc += w * v;
      wsum += w;
    }
  return wsum > 0 ? acc / wsum : std::nan("");
}

std::vector<double> speeds(const VectorField& f) {
  std::vector<double> s(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) s[k] = display_speed(f, k);
  return s;
}

}  // namespace

double display_speed(const VectorField& f, std::size_t k) {
  if (!has_value(f.flag[k])) return std::nan("");
  if (f.calibration.has_scale() && f.calibration.has_fps()) {
    const cv::Point2d w = f.calibration.velocity_mm_s({f.u[k], f.v[k]});
    return std::hypot(w.x, w.y);
  }
  return std::hypot(f.u[k], f.v[k]);
}

const char* display_speed_unit(const VectorField& f) {
  return f.calibration.has_scale() && f.calibration.has_fps() ? "mm/s" : "px/frame";
}

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

double robust_display_speed(const VectorField& f) {
  std::vector<double> s;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (const double v = display_speed(f, k); std::isfinite(v)) s.push_back(v);
  return percentile(std::move(s), kDisplayPercentile);
}

double max_display_speed(const VectorField& f) {
  double m = 0;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (const double s = display_speed(f, k); std::isfinite(s)) m = std::max(m, s);
  return m;
}

cv::Mat render_overlay(const cv::Mat& frame, const VectorField& f, double vmax, bool arrows) {
  const cv::Mat g = grey8(frame);
  cv::Mat out(g.size(), CV_8UC3);
  const std::vector<double> s = speeds(f);
  const double scale = vmax > 0 ? 1.0 / vmax : 0.0;
  constexpr double alpha = 0.55;
  for (int y = 0; y < g.rows; ++y) {
    const std::uint8_t* src = g.ptr<std::uint8_t>(y);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < g.cols; ++x) {
      const double sp = speed_at(f, s, x, y);
      const double grey = src[x];
      if (std::isnan(sp)) {
        dst[x] = cv::Vec3b(src[x], src[x], src[x]);
        continue;
      }
      const cv::Vec3d c = colour_rgb(sp * scale);
      // BGR order for OpenCV.
      for (int q = 0; q < 3; ++q)
        dst[x][2 - q] = cv::saturate_cast<std::uint8_t>((1 - alpha) * grey + alpha * c[q]);
    }
  }
  if (arrows && f.nx() > 1) {
    // Longest arrow about one grid step.
    const double step = f.x[1] - f.x[0];
    double umax = 0;
    for (std::size_t k = 0; k < f.size(); ++k)
      if (has_value(f.flag[k])) umax = std::max(umax, std::hypot(f.u[k], f.v[k]));
    const double k_len = umax > 0 ? step / umax : 0.0;
    const int thick = std::max(1, static_cast<int>(std::lround(g.cols / 800.0)));
    for (int j = 0; j < f.ny(); ++j)
      for (int i = 0; i < f.nx(); ++i) {
        const std::size_t k = f.index(i, j);
        if (!has_value(f.flag[k])) continue;
        const cv::Point2d p0(f.x[i], f.y[j]), d(f.u[k] * k_len, f.v[k] * k_len);
        const cv::Scalar col =
            f.flag[k] == VectorFlag::Valid ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 255);
        cv::arrowedLine(out, p0, p0 + d, col, thick, cv::LINE_AA, 0, 0.3);
      }
  }
  return out;
}

double arrow_reference(const VectorField& f, double* length_px) {
  const double step = f.nx() > 1 ? f.x[1] - f.x[0] : 16.0;
  std::vector<double> m;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (has_value(f.flag[k])) m.push_back(std::hypot(f.u[k], f.v[k]));
  const double umax = percentile(std::move(m), kDisplayPercentile);
  if (length_px) *length_px = step;
  if (!(umax > 0)) return 0.0;
  if (f.calibration.has_scale() && f.calibration.has_fps())
    return umax * f.calibration.mm_per_px * f.calibration.fps;
  return umax;
}

std::string overlay_time_stamp(const VectorField& f) {
  std::ostringstream s;
  if (f.calibration.has_fps()) s << "t = " << format_fixed(f.time_s(), 3) << " s   ";
  s << "frames " << f.frame_a << "-" << f.frame_b;
  if (f.averaged > 1) s << " (" << f.averaged << " fields)";
  return s.str();
}

void annotate_overlay(cv::Mat& bgr, const VectorField& f, double vmax) {
  const double k = std::max(1.0, bgr.cols / 640.0);  // text and bar grow with the frame
  const int thick = std::max(1, static_cast<int>(std::lround(k)));
  const double font = 0.45 * k;
  const auto text = [&](const std::string& t, cv::Point at) {
    // Dark outline under white text: readable on any colour of the map.
    cv::putText(bgr, t, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), thick + 2,
                cv::LINE_AA);
    cv::putText(bgr, t, at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), thick,
                cv::LINE_AA);
  };
  const int pad = static_cast<int>(8 * k);
  text(overlay_time_stamp(f), {pad, pad + static_cast<int>(12 * k)});
  // Colour bar along the right edge, top = vmax.
  const int bw = static_cast<int>(12 * k), bh = std::max(20, bgr.rows * 2 / 5);
  const int bx = bgr.cols - bw - static_cast<int>(70 * k), by = pad + static_cast<int>(20 * k);
  if (bx > pad && by + bh < bgr.rows) {
    for (int y = 0; y < bh; ++y) {
      const cv::Vec3d c = colour_rgb(1.0 - static_cast<double>(y) / (bh - 1));
      cv::line(bgr, {bx, by + y}, {bx + bw - 1, by + y}, cv::Scalar(c[2], c[1], c[0]));
    }
    cv::rectangle(bgr, {bx - 1, by - 1}, {bx + bw, by + bh}, cv::Scalar(255, 255, 255));
    const int tx = bx + bw + static_cast<int>(4 * k);
    text(format_fixed(vmax, vmax >= 10 ? 1 : 2), {tx, by + static_cast<int>(8 * k)});
    text("0", {tx, by + bh});
    text(display_speed_unit(f), {tx, by + bh / 2});
  }
  // Reference arrow, bottom left: the length of the longest arrow and what it stands for.
  double len = 0;
  const double ref = arrow_reference(f, &len);
  if (ref > 0 && f.nx() > 1) {
    const cv::Point a(pad, bgr.rows - pad - static_cast<int>(4 * k));
    const cv::Point b(a.x + static_cast<int>(std::lround(len)), a.y);
    cv::arrowedLine(bgr, a, b, cv::Scalar(0, 0, 0), thick + 2, cv::LINE_AA, 0, 0.3);
    cv::arrowedLine(bgr, a, b, cv::Scalar(255, 255, 255), thick, cv::LINE_AA, 0, 0.3);
    text(format_fixed(ref, ref >= 10 ? 1 : 2) + " " + display_speed_unit(f),
         {b.x + static_cast<int>(6 * k), a.y + static_cast<int>(4 * k)});
  }
}

void plot_field_png(const std::filesystem::path& png, const cv::Mat& frame, const VectorField& f,
                    double vmax_in, OutputSet* outputs) {
  const double vmax = vmax_in > 0 ? vmax_in : std::max(robust_display_speed(f), 1e-12);
  const cv::Mat full = render_overlay(frame, f, vmax, false);
  // gnuplot reads the picture as text: keep it near 600 px on its long side.
  const double k = std::min(1.0, 600.0 / std::max(full.cols, full.rows));
  cv::Mat small;
  cv::resize(full, small, cv::Size(), k, k, cv::INTER_AREA);
  // Axes in mm when the calibration has a scale (origin and y direction as the outputs'),
  // else in px; vectors drawn to the same scale in either.
  const Calibration& cal = f.calibration;
  const bool mm = cal.has_scale();
  const auto axis = [&](double x, double y) { return mm ? cal.to_mm({x, y}) : cv::Point2d(x, y); };
  const double sx = mm ? cal.mm_per_px : 1.0,
               sy = mm ? (cal.y_up ? -cal.mm_per_px : cal.mm_per_px) : 1.0;
  std::vector<double> ix, iy, r, gch, b;
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) {
      const cv::Vec3b c = small.at<cv::Vec3b>(y, x);
      const cv::Point2d p = axis((x + 0.5) / k - 0.5, (y + 0.5) / k - 0.5);
      ix.push_back(p.x);
      iy.push_back(p.y);
      r.push_back(c[2]);
      gch.push_back(c[1]);
      b.push_back(c[0]);
    }
  std::vector<double> ax, ay, adx, ady, rx, ry, rdx, rdy;
  double step = 16.0;
  const double ref = arrow_reference(f, &step);
  double umax = 0;
  for (std::size_t q = 0; q < f.size(); ++q)
    if (has_value(f.flag[q])) umax = std::max(umax, std::hypot(f.u[q], f.v[q]));
  const double klen = umax > 0 ? step / umax : 0.0;
  for (int j = 0; j < f.ny(); ++j)
    for (int i = 0; i < f.nx(); ++i) {
      const std::size_t q = f.index(i, j);
      if (!has_value(f.flag[q])) continue;
      auto& X = f.flag[q] == VectorFlag::Valid ? ax : rx;
      auto& Y = f.flag[q] == VectorFlag::Valid ? ay : ry;
      auto& DX = f.flag[q] == VectorFlag::Valid ? adx : rdx;
      auto& DY = f.flag[q] == VectorFlag::Valid ? ady : rdy;
      const cv::Point2d p = axis(f.x[i], f.y[j]);
      X.push_back(p.x);
      Y.push_back(p.y);
      DX.push_back(f.u[q] * klen * sx);
      DY.push_back(f.v[q] * klen * sy);
    }
  const double W = frame.cols, H = frame.rows;
  const cv::Point2d lo = axis(-0.5, -0.5), hi = axis(W - 0.5, H - 0.5);
  const int width = 900, height = std::clamp(static_cast<int>(900 * H / W) + 60, 300, 1400);
  GnuplotFigure fig(width, height);
  fig.data("img", {ix, iy, r, gch, b});
  if (!ax.empty()) fig.data("vec", {ax, ay, adx, ady});
  if (!rx.empty()) fig.data("rep", {rx, ry, rdx, rdy});
  const std::vector<double> cbx{-1e9}, cby{-1e9}, cbz{0.0};
  fig.data("cb", {cbx, cby, cbz});
  std::ostringstream pal;
  pal << "set palette defined (";
  for (std::size_t q = 0; q < kStops.size(); ++q) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "'#%02x%02x%02x'", static_cast<int>(kStops[q][0]),
                  static_cast<int>(kStops[q][1]), static_cast<int>(kStops[q][2]));
    pal << (q ? ", " : "") << static_cast<double>(q) / (kStops.size() - 1) << " " << hex;
  }
  pal << ")";
  std::ostringstream title;
  title << "speed [" << display_speed_unit(f) << "], " << overlay_time_stamp(f);
  const std::string unit = mm ? "mm" : "px";
  // The picture's top row at the top: [bottom:top] reverses gnuplot's axis for y down and
  // keeps it for y up.
  const double y_top = lo.y, y_bottom = hi.y;
  fig << pal.str() << "set cbrange [0:" + std::to_string(vmax) + "]"
      << "set cblabel " + gnuplot_quote(std::string("speed [") + display_speed_unit(f) + "]")
      << "set title " + gnuplot_quote(title.str())
      << "set xrange [" + std::to_string(lo.x) + ":" + std::to_string(hi.x) + "]"
      << "set yrange [" + std::to_string(y_bottom) + ":" + std::to_string(y_top) + "]"
      << "set size ratio -1"
      << "set xlabel " + gnuplot_quote("x [" + unit + "]")
      << "set ylabel " + gnuplot_quote("y [" + unit + "]" + (mm && cal.y_up ? " (up)" : " (down)"))
      << "set key off";
  if (ref > 0) {
    // Reference arrow in the lower left corner of the picture: the longest arrow's length and
    // the speed it stands for.
    const cv::Point2d a = axis(0.04 * W, 0.95 * H);
    const cv::Point2d e(a.x + step * sx, a.y);
    fig << "set arrow 1 from " + std::to_string(a.x) + "," + std::to_string(a.y) + " to " +
               std::to_string(e.x) + "," + std::to_string(e.y) + " front lc rgb 'white' lw 2"
        << "set label 1 " +
               gnuplot_quote(format_fixed(ref, ref >= 10 ? 1 : 2) + " " + display_speed_unit(f)) +
               " at " + std::to_string(e.x + 0.01 * (hi.x - lo.x)) + "," + std::to_string(a.y) +
               " front tc rgb 'white'";
  }
  std::string plot =
      "plot $img using 1:2:3:4:5 with rgbimage, $cb using 1:2:3 with points "
      "lc palette pt 7 ps 0";
  if (!ax.empty()) plot += ", $vec using 1:2:3:4 with vectors lc rgb 'white' lw 1.2";
  if (!rx.empty()) plot += ", $rep using 1:2:3:4 with vectors lc rgb 'red' lw 1.2";
  fig << plot;
  fig.render_png(png, outputs);
}

struct OverlayVideo::Impl {
  std::unique_ptr<FrameSink> sink;
  double vmax;
};

namespace {
// An overlay is for watching: as .mp4 or .mov it is H.264, which browsers and slides play;
// elsewhere the sink's default (lossless FFV1, or a PNG folder).
std::string overlay_codec(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".mp4" || ext == ".mov" ? "h264" : "";
}
}  // namespace

OverlayVideo::OverlayVideo(const std::filesystem::path& path, double fps, double vmax,
                           OutputSet* outputs)
    : impl_(std::make_unique<Impl>(
          Impl{create_frame_sink(path, {fps > 0 ? fps : 10.0, overlay_codec(path), 95, outputs}),
               vmax})) {}
OverlayVideo::~OverlayVideo() = default;

void OverlayVideo::write(const cv::Mat& frame, const VectorField& f) {
  auto& m = *impl_;
  if (!(m.vmax > 0)) m.vmax = std::max(robust_display_speed(f), 1e-12);
  cv::Mat out = render_overlay(frame, f, m.vmax);
  annotate_overlay(out, f, m.vmax);
  m.sink->write(out);
}

void OverlayVideo::commit() {
  impl_->sink->commit();
}

}  // namespace gd::piv
