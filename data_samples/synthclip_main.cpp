// `synthclip`: synthetic particle footage with a known displacement field, and its ground
// truth on a grid, so PIV can be scored without any download.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/cli.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "core/synthetic_particles.hpp"
#include "data_samples/displacement_fields.hpp"
#include "data_samples/synthetic_droplet.hpp"

namespace {
cv::Point2d parse_pair(const std::string& s, const char* key) {
  std::istringstream in(s);
  double a = 0, b = 0;
  char c = 0;
  if (!(in >> a >> c >> b) || c != ',' || !(in >> std::ws).eof())
    throw gd::Error::at_key("", key, "expected 'a,b', got '" + s + "'");
  if (!std::isfinite(a) || !std::isfinite(b))
    throw gd::Error::at_key("", key, "expected two finite numbers, got '" + s + "'");
  return {a, b};
}

std::string readable(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

void check_range(const char* key, double v, double lo, double hi, bool lo_open, const char* unit) {
  if (std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi) return;
  throw gd::Error::at_key("", key,
                          std::string("must be in ") + (lo_open ? "(" : "[") + readable(lo) + ", " +
                              readable(hi) + "] " + unit + " (got " + readable(v) + ")");
}

// The frame size, checked before anything is rendered: a frame too large for memory would
// otherwise be found out minutes and gigabytes later.
cv::Size checked_size(const std::string& text, double ppp, int margin_px) {
  const cv::Point2d wh = parse_pair(text, "--size");
  constexpr double kMaxSide = 16384;  // beyond what the video writers and viewers take
  if (!(wh.x >= 16 && wh.y >= 16 && wh.x <= kMaxSide && wh.y <= kMaxSide) ||
      wh.x != std::floor(wh.x) || wh.y != std::floor(wh.y))
    throw gd::Error::at_key("", "--size",
                            "width and height must be whole numbers in [16, " + readable(kMaxSide) +
                                "] px (got " + text + ")");
  // Per pixel: the float64 accumulator and its noise (8 + 8 bytes), the frame (up to 2) and
  // the encoder's copy (up to 2); per particle about 40 bytes.
  const double px = wh.x * wh.y;
  const double particles = ppp * (wh.x + 2 * margin_px) * (wh.y + 2 * margin_px);
  const double bytes = 20 * px + 40 * particles;
  const double ram =
      static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (ram > 0 && bytes > 0.5 * ram)
    throw gd::Error::at_key("", "--size",
                            text + " px needs about " + readable(bytes / 1e9) +
                                " GB of memory per frame, more than half of this machine's " +
                                readable(ram / 1e9) + " GB");
  return {static_cast<int>(wh.x), static_cast<int>(wh.y)};
}
// The droplet clip and its truth: the leading edges and α(y_h) the tracker should find.
void write_droplet_clip(const std::string& mode, gd::samples::DropletClipParams dp,
                        const std::string& size, int frames, double fps, std::uint64_t seed,
                        const std::string& out, const std::string& truth, gd::Provenance prov,
                        bool quiet) {
  using Mode = gd::samples::DropletClipParams::Mode;
  dp.mode = mode == "straight" ? Mode::Straight : Mode::Split;
  check_range("--scale", dp.mm_per_px, 0, 100, true, "mm/px");
  check_range("--alpha-asym", dp.alpha_asym_deg, 0, 90, true, "deg");
  check_range("--k2", dp.k2_per_mm, 0, 100, false, "1/mm");
  dp.size = checked_size(size, 0, 0);
  dp.origin_px = {dp.size.width / 2.0, dp.size.height * 0.26};
  dp.frames = frames;
  dp.fps = fps;
  dp.seed = seed;
  prov.calibration.mm_per_px = dp.mm_per_px;
  const gd::samples::SyntheticDropletClip clip(dp);
  auto sink = gd::create_frame_sink(out, {fps, "", 95, prov.outputs.get()});
  gd::Progress progress("synthclip", frames, quiet);
  for (int k = 0; k < frames; ++k) {
    sink->write(clip.render(k));
    progress.advance();
  }
  if (!truth.empty()) {
    gd::CsvWriter csv(truth, prov,
                      {"frame", "t_s", "y_h_mm", "alpha_deg", "left_x_px", "left_y_px",
                       "right_x_px", "right_y_px"});
    for (int k = 0; k < frames; ++k) {
      const auto l = clip.left_edge_px(k), r = clip.right_edge_px(k);
      csv.row({double(k), k / fps, clip.y_h_mm(k), clip.alpha_deg(k), l.x, l.y, r.x, r.y});
    }
    csv.commit();
  }
  sink->commit();
  prov.outputs->commit();
  progress.finish();
}

// Both outputs are checked before any frame is drawn, and land together.
std::shared_ptr<gd::OutputSet> declare_outputs(const std::string& out, const std::string& truth) {
  auto set = std::make_shared<gd::OutputSet>("synthclip");
  const std::filesystem::path o(out);
  set->declare(o, out.back() == '/' || !o.has_extension() ? gd::AtomicPath::Kind::Directory
                                                          : gd::AtomicPath::Kind::File);
  if (!truth.empty()) set->declare(truth, gd::AtomicPath::Kind::File);
  return set;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"synthclip: synthetic particle footage with a known displacement field",
               "synthclip"};
  gd::CommonOptions common;
  gd::add_common_options(app, common,
                         "synthclip --field vortex --frames 20 -o clip.avi --truth truth.csv");
  gd::samples::FieldSpec field;
  gd::ParticleImageParams p;
  std::string out, truth, shift = "2,1", size = "256,256";
  int frames = 10, grid = 16, bits = 8;
  double fps = 50;
  app.add_option("-o,--output", out, "video (.avi FFV1 lossless, .mp4), .tif stack or PNG folder")
      ->required();
  app.add_option("--truth", truth, "ground truth CSV: field at grid points");
  app.add_option("--field", field.kind, "uniform | shear | vortex | rotation")
      ->capture_default_str();
  app.add_option("--shift", shift, "uniform part u,v [px/frame]")->capture_default_str();
  app.add_option("--shear", field.shear, "du/dy [1/frame]")->capture_default_str();
  app.add_option("--circulation", field.circulation, "vortex circulation [px^2/frame]")
      ->capture_default_str();
  app.add_option("--core", field.core_px, "vortex core radius [px]")->capture_default_str();
  app.add_option("--omega", field.omega, "rotation rate [rad/frame]")->capture_default_str();
  app.add_option("--size", size, "width,height [px]")->capture_default_str();
  app.add_option("--frames", frames, "number of frames")
      ->check(gd::positive_number())
      ->capture_default_str();
  app.add_option("--diameter", p.diameter_px, "particle image diameter [px]")
      ->capture_default_str();
  app.add_option("--ppp", p.density_ppp, "particles per pixel")->capture_default_str();
  app.add_option("--noise", p.noise_sigma, "sensor noise sigma [counts]")->capture_default_str();
  app.add_option("--bits", bits, "8 or 16")->check(CLI::IsMember({8, 16}))->capture_default_str();
  app.add_option("--seed", p.seed, "random seed")->capture_default_str();
  app.add_option("--fps", fps, "frame rate written into the video")->capture_default_str();
  app.add_option("--grid", grid, "ground-truth grid spacing [px]")->capture_default_str();
  std::string droplet;
  gd::samples::DropletClipParams dp;
  auto* d = "Granular droplet footage (instead of particle images)";
  app.add_option("--droplet", droplet,
                 "split: a droplet splitting along known paths; straight: a small one sinking")
      ->check(CLI::IsMember({"split", "straight"}))
      ->group(d);
  app.add_option("--alpha-asym", dp.alpha_asym_deg, "asymptotic splitting angle [deg]")
      ->group(d)
      ->capture_default_str();
  app.add_option("--k2", dp.k2_per_mm, "decay rate of alpha(y_h) [1/mm]")
      ->group(d)
      ->capture_default_str();
  app.add_option("--split-frame", dp.split_frame, "first frame the daughters are apart")
      ->group(d)
      ->capture_default_str();
  app.add_option("--scale,--mm-per-px", dp.mm_per_px, "scale of the droplet footage [mm/px]")
      ->group(d)
      ->capture_default_str();

  const std::vector<gd::RenamedFlag> renamed{{"--mm-per-px", "--scale"}};
  return gd::run_cli(
      "synthclip", app, argc, argv,
      [&] {
        check_range("--fps", fps, 0, 1e6, true, "frames/s");
        gd::Provenance prov = gd::Provenance::for_tool("synthclip", argc, argv);
        prov.calibration.fps = fps;
        if (out.empty()) throw gd::Error("-o", "empty output path");
        prov.outputs = declare_outputs(out, truth);
        if (!droplet.empty()) {
          write_droplet_clip(droplet, dp, size, frames, fps, p.seed, out, truth, prov,
                             common.quiet);
          return;
        }
        field.shift = parse_pair(shift, "--shift");
        check_range("--ppp", p.density_ppp, 0, 1, true, "particles per pixel");
        check_range("--diameter", p.diameter_px, 0, 64, true, "px");
        check_range("--noise", p.noise_sigma, 0, 1e4, false, "counts");
        check_range("--shear", field.shear, -100, 100, false, "1/frame");
        check_range("--circulation", field.circulation, -1e9, 1e9, false, "px^2/frame");
        check_range("--core", field.core_px, 0, 1e6, true, "px");
        check_range("--omega", field.omega, -10, 10, false, "rad/frame");
        p.size = checked_size(size, p.density_ppp, p.margin_px);
        // A grid of 0 (or less) never advances: the truth table would grow without end.
        if (grid < 1 || grid > std::max(p.size.width, p.size.height))
          throw gd::Error::at_key("", "--grid",
                                  "must be a whole number of px in [1, " +
                                      std::to_string(std::max(p.size.width, p.size.height)) +
                                      "] (got " + std::to_string(grid) + ")");
        p.depth = bits == 16 ? CV_16U : CV_8U;
        const auto f = gd::samples::make_field(field, p.size);

        auto sink = gd::create_frame_sink(out, {fps, "", 95, prov.outputs.get()});
        gd::ParticleImageGenerator gen(p);
        gd::Progress progress("synthclip", frames, common.quiet);
        for (int k = 0; k < frames; ++k) {
          if (k) gen.advance(f);
          sink->write(gen.render());
          progress.advance();
        }
        if (!truth.empty()) {
          gd::CsvWriter csv(truth, prov, {"x_px", "y_px", "u_px", "v_px"});
          for (int y = grid / 2; y < p.size.height; y += grid)
            for (int x = grid / 2; x < p.size.width; x += grid) {
              const cv::Point2d d = f({double(x), double(y)});
              csv.row({double(x), double(y), d.x, d.y});
            }
          csv.commit();
        }
        sink->commit();
        prov.outputs->commit();
        progress.finish();
      },
      renamed);
}
