#include "tests/tracking/band_clip.hpp"

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/generated_source.hpp"

namespace gd::testing {

namespace {

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t site_key(std::uint64_t kind, std::uint64_t part, long row, long col) {
  return (kind << 56) ^ (part << 48) ^ (static_cast<std::uint64_t>(row + 4096) << 20) ^
         static_cast<std::uint64_t>(col + 4096);
}

// The sites of a hexagonal lattice of this spacing over a disc's bounding box, row by row from the
// top, every other row shifted by half a spacing: f(x, y, row, col).
template <class F>
void for_each_hex_site(cv::Point2d centre, double radius, double spacing, F&& f) {
  const double pitch = spacing * std::sqrt(3.0) / 2.0;
  for (double y = centre.y - radius; y <= centre.y + radius; y += pitch) {
    const long row = std::lround((y - centre.y) / pitch);
    long col = 0;
    for (double x = centre.x - radius + (row % 2 ? spacing / 2.0 : 0.0); x <= centre.x + radius;
         x += spacing, ++col)
      f(x, y, row, col);
  }
}

}  // namespace

bool BandClip::site_kept(std::uint64_t site, double share) const {
  if (share >= 1.0) return true;
  const double u =
      static_cast<double>(mix(p_.seed * 0x2545f4914f6cdd1dULL ^ mix(site)) >> 11) * 0x1.0p-53;
  return u < share;
}

BandClip::BandClip(BandClipParams p) : p_(p) {
  std::mt19937_64 rng(p_.seed);
  const double db = p_.bulk_mm / p_.mm_per_px;
  const auto n =
      static_cast<std::size_t>(p_.bulk_area_fraction * p_.size.area() / (M_PI * db * db / 4.0));
  std::uniform_real_distribution<double> ux(0.0, p_.size.width), uy(0.0, p_.size.height), u(0, 1);
  // Hard discs by random sequential addition (a brute-force neighbour check is fast enough for
  // the few thousand of a test clip).
  for (std::size_t tries = 0; bulk_.size() < n && tries < 30 * n; ++tries) {
    const cv::Point2d q(ux(rng), uy(rng));
    bool free = true;
    for (const auto& b : bulk_)
      if (std::abs(b.x - q.x) < db && cv::norm(b - q) < db) {
        free = false;
        break;
      }
    if (!free) continue;
    bulk_.push_back(q);
    tracer_.push_back(u(rng) < p_.tracer_fraction);
  }
}

std::vector<BandClip::Disc> BandClip::lobes(int f) const {
  const double s = p_.mm_per_px, r = p_.lobe_radius_mm / s;
  const double half = r + (p_.gap_mm / 2.0 + p_.apart_mm_per_frame * f) / s;
  const cv::Point2d c(0.4 * p_.size.width, 0.3 * p_.size.height + p_.sink_mm_per_frame * f / s);
  std::vector<Disc> out{{{c.x - half, c.y}, r}, {{c.x + half, c.y}, r}};
  if (p_.second_droplet_mm > 0)
    out.push_back(
        {{c.x + half + r + 3.0 * p_.second_droplet_mm / s, c.y}, p_.second_droplet_mm / s});
  return out;
}

double BandClip::band_px(int f) const {
  const double t =
      p_.band_start_mm / p_.mm_per_px * (1.0 - static_cast<double>(f) / p_.band_zero_frame);
  return t >= droplet_px() ? t : 0.0;
}

int BandClip::detachment_frame() const {
  for (int f = 0; f < p_.frames; ++f)
    if (band_px(f) <= 0.0) return f;
  return p_.frames;
}

double BandClip::velocity_angle_deg() const {
  return 2.0 * std::atan2(p_.apart_mm_per_frame, p_.sink_mm_per_frame) * 180.0 / M_PI;
}

cv::Rect2d BandClip::band(int f) const {
  const double t = band_px(f);
  if (t <= 0) return {};
  const auto l = lobes(f);
  const double yc = l[0].c.y + p_.band_offset_mm / p_.mm_per_px;
  return {l[0].c.x, yc - t / 2.0, l[1].c.x - l[0].c.x, t};
}

cv::Mat BandClip::render(int f) const {
  const double d = droplet_px(), db = p_.bulk_mm / p_.mm_per_px;
  const gd::Appearance a = gd::Appearance::flat_discs();
  cv::Mat acc(p_.size, CV_64F, cv::Scalar(a.background));
  const auto discs = lobes(f);
  const cv::Rect2d b = band(f);
  auto in_droplet = [&](cv::Point2d q, double margin) {
    for (const auto& k : discs)
      if (cv::norm(q - k.c) < k.r + margin) return true;
    return b.area() > 0 && q.x > b.x - margin && q.x < b.x + b.width + margin &&
           q.y > b.y - margin && q.y < b.y + b.height + margin;
  };
  std::mt19937_64 rng(p_.seed * 1000003ULL + static_cast<std::uint64_t>(f));
  std::normal_distribution<double> jit(0.0, 0.3);
  for (std::size_t i = 0; i < bulk_.size(); ++i) {
    const cv::Point2d q = bulk_[i] + cv::Point2d(jit(rng), jit(rng));
    if (in_droplet(q, db / 2.0)) continue;
    gd::draw_bead_max(acc, q, db, tracer_[i] ? a.tracer : a.bulk, a);
  }
  // Lobes: a hexagonal packing of whole particles inside each disc.
  const double pitch = d * std::sqrt(3.0) / 2.0;
  std::normal_distribution<double> small(0.0, 0.05 * d);
  // A site's particle is there or not for the whole clip (it moves with its lobe).
  for (std::size_t k = 0; k < discs.size(); ++k) {
    const Disc& disc = discs[k];
    for_each_hex_site(disc.c, disc.r, d, [&](double x, double y, long row, long col) {
      const cv::Point2d q(x + small(rng), y + small(rng));
      if (cv::norm(q - disc.c) <= disc.r - d / 2.0 &&
          site_kept(site_key(1, k, row, col), p_.coverage))
        gd::draw_bead_max(acc, q, d, a.droplet, a);
    });
  }
  // The band: rows of touching particles spread evenly so that the outer rows' outlines lie on
  // the band's edges.
  if (b.area() > 0) {
    const int rows = static_cast<int>(std::ceil((b.height - d) / pitch - 1e-9)) + 1;
    const double step = rows > 1 ? (b.height - d) / (rows - 1) : 0.0;
    for (int i = 0; i < rows; ++i) {
      const double y = b.y + d / 2.0 + i * step;
      long col = 0;
      for (double x = b.x + (i % 2 ? d / 2.0 : 0.0); x <= b.x + b.width; x += d, ++col) {
        const cv::Point2d q(x + small(rng), y);
        if (!site_kept(site_key(2, 0, i, col), 1.0 - p_.band_bulk_fraction)) {
          const bool tracer = site_kept(site_key(3, 0, i, col), p_.tracer_fraction);
          gd::draw_bead_max(acc, q, db, tracer ? a.tracer : a.bulk, a);
        } else if (site_kept(site_key(1, 7, i, col), p_.coverage)) {
          gd::draw_bead_max(acc, q, d, a.droplet, a);
        }
      }
    }
  }
  // Occluders: black bulk beads in front, hiding what is behind them (drawn over, not maxed).
  if (p_.occluder_fraction > 0) {
    const double opitch = db * std::sqrt(3.0) / 2.0;
    const auto occlude = [&](cv::Point2d q) {
      cv::circle(acc,
                 cv::Point(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y))),
                 static_cast<int>(std::lround(db / 2.0)), cv::Scalar(a.background), cv::FILLED);
    };
    for (std::size_t k = 0; k < discs.size(); ++k) {
      const Disc& disc = discs[k];
      for_each_hex_site(disc.c, disc.r, db, [&](double x, double y, long row, long col) {
        if (cv::norm(cv::Point2d(x, y) - disc.c) <= disc.r &&
            site_kept(site_key(4, k, row, col), p_.occluder_fraction))
          occlude({x, y});
      });
    }
    if (b.area() > 0) {
      // The band's occluders stay where they are along it as it thins (its own lattice).
      long col = 0;
      for (double x = b.x; x <= b.x + b.width; x += db, ++col)
        for (int i = 0; i * opitch <= b.height; ++i)
          if (site_kept(site_key(5, 0, i, col), p_.occluder_fraction))
            occlude({x, b.y + db / 2.0 + i * opitch});
    }
  }
  if (p_.blur_px > 0) cv::GaussianBlur(acc, acc, cv::Size(0, 0), p_.blur_px);
  gd::SensorModel sensor{p_.noise_sigma, 0, p_.seed * 7919ULL};
  sensor.gradient = p_.gradient;
  return gd::expose(acc, sensor, static_cast<std::uint64_t>(f));
}

std::unique_ptr<gd::FrameSource> band_source(std::shared_ptr<const BandClip> clip) {
  const auto& p = clip->params();
  return std::make_unique<gd::GeneratedSource>(
      "band clip", p.fps, p.size, p.frames,
      [clip](long i) { return clip->render(static_cast<int>(i)); });
}

}  // namespace gd::testing
