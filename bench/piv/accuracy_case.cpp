// `piv_accuracy_case`: one synthetic PIV pair for bench/piv/accuracy, with the exact
// displacement at every pixel, so both PIV programs can be scored the same way (the truth
// averaged over each program's own final window).
//
//   piv_accuracy_case OUT_DIR --field vortex --circulation 2000 --core 60 --seed 3 ...
// writes OUT_DIR/a.png, OUT_DIR/b.png and OUT_DIR/truth.npy (float32, rows x cols x 2: u, v).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "core/cli.hpp"
#include "core/error.hpp"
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

// The generator moves a particle from q by D(q) = f(q + f(q)/2) (RK2). The displacement
// "at" x is that of the particle whose path is centred on x: q + D(q)/2 = x.
cv::Point2d central_truth(const gd::DisplacementField& f, cv::Point2d x) {
  auto d = [&](cv::Point2d q) { return f(q + 0.5 * f(q)); };
  cv::Point2d q = x - 0.5 * f(x);
  for (int it = 0; it < 30; ++it) q = x - 0.5 * d(q);
  return d(q);
}

// NumPy .npy v1.0: magic, header length, a Python dict literal padded to 64 bytes, raw data.
void write_npy(const std::filesystem::path& path, const cv::Mat& uv) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(uv.rows) + ", " + std::to_string(uv.cols) + ", 2), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  const std::uint16_t len = static_cast<std::uint16_t>(header.size());
  const char len_le[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
  out.write(len_le, 2);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  for (int y = 0; y < uv.rows; ++y)
    out.write(reinterpret_cast<const char*>(uv.ptr<float>(y)),
              static_cast<std::streamsize>(uv.cols * 2 * sizeof(float)));
  if (!out) throw gd::Error(path.string(), "cannot write");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"piv_accuracy_case: one synthetic pair and its exact displacement per pixel",
               "piv_accuracy_case"};
  gd::samples::FieldSpec field;
  gd::ParticleImageParams p;
  p.margin_px = 24;
  std::string out, shift = "0,0", size = "512,512";
  app.add_option("out", out, "output folder (created)")->required();
  app.add_option("--field", field.kind, "uniform | shear | vortex | rotation");
  app.add_option("--shift", shift, "uniform part u,v [px/frame]");
  app.add_option("--shear", field.shear, "du/dy [1/frame]");
  app.add_option("--circulation", field.circulation, "vortex circulation [px^2/frame]");
  app.add_option("--core", field.core_px, "vortex core radius [px]");
  app.add_option("--size", size, "width,height [px]");
  app.add_option("--diameter", p.diameter_px, "particle image diameter [px]");
  app.add_option("--ppp", p.density_ppp, "particles per pixel");
  app.add_option("--noise", p.noise_sigma, "sensor noise sigma [counts]");
  app.add_option("--seed", p.seed, "random seed");
  return gd::run_cli("piv_accuracy_case", app, argc, argv, [&] {
    field.shift = parse_pair(shift, "--shift");
    const cv::Point2d wh = parse_pair(size, "--size");
    p.size = cv::Size(static_cast<int>(wh.x), static_cast<int>(wh.y));
    const gd::DisplacementField f = gd::samples::make_field(field, p.size);
    gd::ParticleImageGenerator gen(p);
    const cv::Mat a = gen.render();
    gen.advance(f);
    const cv::Mat b = gen.render();
    const std::filesystem::path dir(out);
    std::filesystem::create_directories(dir);
    if (!cv::imwrite((dir / "a.png").string(), a) || !cv::imwrite((dir / "b.png").string(), b))
      throw gd::Error(out, "cannot write the images");
    cv::Mat uv(p.size, CV_32FC2);
    for (int y = 0; y < p.size.height; ++y)
      for (int x = 0; x < p.size.width; ++x) {
        const cv::Point2d t = central_truth(f, {double(x), double(y)});
        uv.at<cv::Vec2f>(y, x) = {static_cast<float>(t.x), static_cast<float>(t.y)};
      }
    write_npy(dir / "truth.npy", uv);
  });
}
