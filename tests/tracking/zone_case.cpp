#include "tests/tracking/zone_case.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "core/json_writer.hpp"
#include "piv/field_output.hpp"
#include "tracking/track_names.hpp"
#include "tracking/track_outputs.hpp"

namespace gd::tracking::test {

namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 512, kHeight = 384, kStep = 16;
constexpr double kRamp = 4.0;

struct Droplet {
  double xc, y0, hs, a, b;  // centre of the chord, half span, still semi-axes [px]
  double tilt;              // of the chord [rad]; > 0: the right edge lower
  double hollow = 0;        // rise of the underside's middle above the chord [px]
  // The underside, η along the chord's normal (negative: above the chord).
  double eta_under(double xi) const {
    return std::abs(xi) < hs ? -hollow * (1.0 - (xi / hs) * (xi / hs)) : 0.0;
  }
  // Chord and normal (pointing under the droplet) directions.
  cv::Point2d e() const { return {std::cos(tilt), std::sin(tilt)}; }
  cv::Point2d n() const { return {-std::sin(tilt), std::cos(tilt)}; }
  cv::Point2d left() const { return cv::Point2d(xc, y0) - hs * e(); }
  cv::Point2d right() const { return cv::Point2d(xc, y0) + hs * e(); }
};

struct Motion {
  double xc0, y00, vx, vy, hs0, dhs, fa, b0, db, tilt, hollow = 0;
  Droplet at(double t) const {
    const double hs = hs0 + dhs * t;
    return {xc0 + vx * t, y00 + vy * t, hs, fa * hs, b0 + db * t, tilt, hollow};
  }
};

// Speed [px/frame] and direction of the synthetic bulk at (x, y).
cv::Point2d velocity(const Droplet& d, double x, double y, double thr, double bulk, bool still) {
  double speed = bulk;
  const cv::Point2d q = cv::Point2d(x, y) - cv::Point2d(d.xc, d.y0);
  const double xi = q.dot(d.e()), eta = q.dot(d.n());  // along the chord, below it
  const cv::Point2d vl = d.left() - 30 * d.e() - 20 * d.n(),
                    vr = d.right() + 30 * d.e() - 20 * d.n();
  const cv::Point2d p(x, y);
  const cv::Point2d c = cv::norm(p - vl) < cv::norm(p - vr) ? vl : vr;
  if (eta >= d.eta_under(xi)) {
    // The transition crosses the threshold exactly on the half-ellipse, linear in r from 0 at
    // r = 1 - 1/k to the bulk's speed: with k = 4 and semi-axes of 40-90 px that is 2-4 grid
    // spacings, as wide as PIV with 32 px windows sees any transition.
    const double r = std::hypot(xi / d.a, eta / d.b);
    if (still) speed = std::clamp(thr * (1.0 + kRamp * (r - 1.0)), 0.0, bulk);
  } else if (std::abs(xi) <= d.hs + 10 && eta >= d.eta_under(xi) - 60) {
    speed = 0.05;  // droplet particles follow the walls (Fig. 2b)
  } else {
    speed = bulk * std::min(1.0, cv::norm(p - c) / 40.0);  // slow vortex centres beside it
  }
  const double th = std::atan2(y - c.y, x - c.x) + M_PI / 2;
  return {speed * std::cos(th), speed * std::sin(th)};
}

// Area between the chord and a concave underside inside the still ellipse [px²].
double hollow_area(const Droplet& d) {
  if (d.hollow <= 0) return 0.0;
  const double lim = std::min(d.a, d.hs), h = lim / 4000.0;
  double sum = 0;
  for (double xi = -lim + h / 2; xi < lim; xi += h) {
    const double ellipse = -d.b * std::sqrt(std::max(0.0, 1.0 - (xi / d.a) * (xi / d.a)));
    sum += -std::max(d.eta_under(xi), ellipse) * h;
  }
  return sum;
}

// The droplet as the tracker would segment it: a band above the underside over the span.
cv::Mat droplet_mask(const Droplet& d, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const cv::Point2d q = cv::Point2d(x, y) - cv::Point2d(d.xc, d.y0);
      const double xi = q.dot(d.e()), eta = q.dot(d.n());
      if (std::abs(xi) <= d.hs && eta < d.eta_under(xi) && eta > d.eta_under(xi) - 50)
        m.at<std::uint8_t>(y, x) = 255;
    }
  return m;
}

// Horizontal extent of the half-ellipse under a tilted chord [px].
double half_ellipse_width(const Droplet& d) {
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i <= 2000; ++i) {
    const double t = M_PI * i / 2000.0;
    const double x = (d.a * std::cos(t) * d.e() + d.b * std::sin(t) * d.n()).x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return hi - lo;
}

}  // namespace

ZoneCase make_zone_case(const fs::path& dir, const ZoneCaseParams& p) {
  fs::create_directories(dir);
  std::mt19937_64 rng(p.seed);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Motion m;
  m.xc0 = U(210, 300);
  m.y00 = U(110, 160);
  m.vx = U(-40, 40);
  m.vy = U(20, 60);
  m.hs0 = U(70, 100);
  m.dhs = U(0, 30);
  m.fa = U(0.6, 0.9);
  m.b0 = U(40, 70);
  m.db = U(-10, 10);
  m.tilt = p.max_tilt_deg * M_PI / 180 * U(-1, 1);
  m.hollow = p.concave_px;
  std::normal_distribution<double> noise(0.0, p.noise_px > 0 ? p.noise_px : 1.0);

  Calibration cal;
  cal.mm_per_px = p.mm_per_px;
  cal.fps = p.fps;
  // The same scale as a world map: x_mm = s x, y_mm = s y (no origin shift, no rotation). Built
  // field by field: GCC 12 warns falsely on copying the optional map of `cal`.
  Calibration piv_cal;
  piv_cal.mm_per_px = p.mm_per_px;
  piv_cal.fps = p.fps;
  if (p.world_map_piv)
    piv_cal.world_map = std::array<double, 6>{0, p.mm_per_px, 0, 0, 0, p.mm_per_px};
  const double to_px = 1.0 / (p.mm_per_px * p.fps);  // mm/s -> px/frame
  const double thr = p.threshold_mm_s * to_px, bulk = 20.0 * to_px;

  std::vector<double> xs, ys;
  for (double x = 15.5; x < kWidth - 8; x += kStep) xs.push_back(x);
  for (double y = 15.5; y < kHeight - 8; y += kStep) ys.push_back(y);

  ZoneCase out;
  out.spacing_mm = kStep * p.mm_per_px;
  std::vector<piv::VectorField> fields;
  for (int k = 0; k < p.fields; ++k) {
    piv::VectorField f(xs, ys);
    if (p.calibrated_piv) f.calibration = piv_cal;
    f.frame_a = p.piv_frame_offset + static_cast<long>(k) * p.stride;
    f.frame_b = f.frame_a + p.stride;
    f.frame_separation = p.stride;
    const double t = 0.5 * static_cast<double>(f.frame_a + f.frame_b) / p.fps;
    const Droplet d = m.at(t);
    out.area_mm2.push_back((M_PI * d.a * d.b / 2 + hollow_area(d)) * p.mm_per_px * p.mm_per_px);
    // Depth is measured vertically from the underside: η / cos(tilt) at the deepest point.
    out.depth_mm.push_back((d.b + d.hollow) / std::cos(d.tilt) * p.mm_per_px);
    out.width_mm.push_back(half_ellipse_width(d) * p.mm_per_px);
    for (int j = 0; j < f.ny(); ++j)
      for (int i = 0; i < f.nx(); ++i) {
        const std::size_t n = f.index(i, j);
        const cv::Point2d w = velocity(d, xs[i], ys[j], thr, bulk, p.still_zone);
        const cv::Point2d q = cv::Point2d(xs[i], ys[j]) - cv::Point2d(d.xc, d.y0);
        const double r = std::hypot(q.dot(d.e()) / d.a, q.dot(d.n()) / d.b);
        f.snr[n] = 5.0;
        f.peak[n] = 0.8;
        if (p.failed_fraction > 0 && r > 1.5 && U(0, 1) < p.failed_fraction) {
          f.flag[n] = piv::VectorFlag::Failed;
          continue;
        }
        f.flag[n] = piv::VectorFlag::Valid;
        f.u[n] = w.x + (p.noise_px > 0 ? noise(rng) : 0.0);
        f.v[n] = w.y + (p.noise_px > 0 ? noise(rng) : 0.0);
      }
    fields.push_back(std::move(f));
  }
  Provenance piv_prov;
  piv_prov.tool = "piv";
  piv_prov.version = "test";
  piv_prov.command_line = "piv synthetic";
  if (p.calibrated_piv) piv_prov.calibration = piv_cal;
  out.piv = dir / "field.h5";
  {
    piv::FieldH5Output h5(out.piv, piv_prov, fields.front(),
                          {{"windows", {64, 32}}, {"stride", p.stride}});
    for (const auto& f : fields) h5.append(f);
    h5.commit();
  }
  out.piv_csv = dir / "field.csv";
  {
    piv::FieldCsvOutput csv(out.piv_csv, piv_prov);
    for (const auto& f : fields) csv.append(f);
    csv.commit();
  }

  // The track folder: every source frame's edges at the ends of the span, on the underside.
  RepetitionResult rep;
  rep.input = "synthetic.avi";
  rep.frame_size = {kWidth, kHeight};
  const long frames = static_cast<long>(p.fields) * p.stride + 1;
  rep.frames_read = frames;
  for (long fr = 0; fr < frames; ++fr) {
    const Droplet d = m.at(static_cast<double>(fr) / p.fps);
    FrameRecord r;
    r.frame = fr;
    r.t_s = static_cast<double>(fr) / p.fps;
    r.left.px = d.left();
    r.left.slice = static_cast<int>(d.left().x / 5);
    r.right.px = d.right();
    r.right.slice = static_cast<int>(d.right().x / 5);
    r.n_fragments = 1;
    r.droplet_area_px = 2 * d.hs * 60;
    rep.records.push_back(r);
  }
  rep.left0 = rep.records.front().left;
  rep.right0 = rep.records.front().right;
  rep.origin_px = (rep.left0.px + rep.right0.px) * 0.5;
  rep.centroid0_px = rep.origin_px - cv::Point2d(0, 30);
  TrackReport report;
  report.repetitions.push_back(rep);
  report.no_split = true;
  Provenance track_prov;
  track_prov.tool = "track";
  track_prov.version = "test";
  track_prov.command_line = "track synthetic";
  track_prov.calibration = cal;
  out.track = dir / "track";
  fs::create_directories(out.track);
  write_edges_csv(out.track / names::kEdgesCsv, report, track_prov);
  write_json(out.track / names::kSummaryJson, summary_json(report, TrackerSettings{}, cal),
             track_prov);
  MaskWriter masks(out.track / names::kMasksH5, track_prov, 2, 5);
  masks.begin_repetition(0, rep.frame_size);
  if (p.write_masks)
    for (long fr = 0; fr < frames; fr += 5)
      masks.add(fr, droplet_mask(m.at(static_cast<double>(fr) / p.fps), rep.frame_size));
  masks.commit();
  return out;
}

}  // namespace gd::tracking::test
