// `synthclip`: synthetic particle footage with a known displacement field, and its ground
// truth on a grid, so PIV can be scored without any download.
#include <cmath>
#include <sstream>

#include "core/cli.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_sink.hpp"
#include "core/progress.hpp"
#include "core/synthetic_particles.hpp"
#include "data_samples/displacement_fields.hpp"

namespace {
cv::Point2d parse_pair(const std::string& s, const char* key) {
  std::istringstream in(s);
  double a = 0, b = 0;
  char c = 0;
  if (!(in >> a >> c >> b) || c != ',')
    throw gd::Error::at_key("", key, "expected 'a,b', got '" + s + "'");
  return {a, b};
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
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--diameter", p.diameter_px, "particle image diameter [px]")
      ->capture_default_str();
  app.add_option("--ppp", p.density_ppp, "particles per pixel")->capture_default_str();
  app.add_option("--noise", p.noise_sigma, "sensor noise sigma [counts]")->capture_default_str();
  app.add_option("--bits", bits, "8 or 16")->check(CLI::IsMember({8, 16}))->capture_default_str();
  app.add_option("--seed", p.seed, "random seed")->capture_default_str();
  app.add_option("--fps", fps, "frame rate written into the video")->capture_default_str();
  app.add_option("--grid", grid, "ground-truth grid spacing [px]")->capture_default_str();

  return gd::run_cli("synthclip", app, argc, argv, [&] {
    gd::Provenance prov = gd::Provenance::for_tool("synthclip", argc, argv);
    prov.calibration.fps = fps;
    field.shift = parse_pair(shift, "--shift");
    const cv::Point2d wh = parse_pair(size, "--size");
    p.size = cv::Size(static_cast<int>(wh.x), static_cast<int>(wh.y));
    if (p.size.width < 16 || p.size.height < 16)
      throw gd::Error::at_key("", "--size", "at least 16x16");
    p.depth = bits == 16 ? CV_16U : CV_8U;
    const auto f = gd::samples::make_field(field, p.size);

    auto sink = gd::create_frame_sink(out, {fps, ""});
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
    progress.finish();
  });
}
