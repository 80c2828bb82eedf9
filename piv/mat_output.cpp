#include "piv/mat_output.hpp"

#include <string>
#include <vector>

#include "core/error.hpp"

namespace gd::piv {

namespace {

// A row-major (ny, nx) field as MATLAB's column-major ny×nx matrix, appended to `out`.
void append_column_major(const std::vector<double>& row_major, std::size_t nx, std::size_t ny,
                         std::vector<double>& out) {
  const std::size_t base = out.size();
  out.resize(base + nx * ny);
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) out[base + i * ny + j] = row_major[j * nx + i];
}

}  // namespace

struct FieldMatOutput::Impl {
  std::filesystem::path path;
  OutputSet* outputs;
  MatVersion version;
  std::vector<double> x, y;
  Calibration calibration;
  // Column-major ny×nx×(fields so far): u, v, snr, pkh, flag, u_mm_s, v_mm_s.
  std::vector<double> series[7];
  std::vector<double> t;
  std::vector<double> moments[4];  // u_mean, v_mean, u_rms, v_rms (ny×nx)
  bool has_moments = false;
};

FieldMatOutput::FieldMatOutput(const std::filesystem::path& path, const Provenance& prov,
                               const VectorField& f, MatVersion version)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.path = path;
  m.outputs = prov.outputs.get();
  m.version = version;
  m.x = f.x;
  m.y = f.y;
  m.calibration = f.calibration;
}

FieldMatOutput::~FieldMatOutput() = default;

void FieldMatOutput::append(const VectorField& f) {
  auto& m = *impl_;
  if (f.x != m.x || f.y != m.y) throw Error(m.path.string(), "field grid changed");
  const std::size_t nx = m.x.size(), ny = m.y.size();
  std::vector<double> flag(f.size()), umm(f.size()), vmm(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    flag[k] = static_cast<double>(f.flag[k]);
    const cv::Point2d w = f.calibration.velocity_mm_s({f.u[k], f.v[k]});
    umm[k] = w.x;
    vmm[k] = w.y;
  }
  const std::vector<double>* src[7] = {&f.u, &f.v, &f.snr, &f.peak, &flag, &umm, &vmm};
  for (int q = 0; q < 7; ++q) append_column_major(*src[q], nx, ny, m.series[q]);
  m.t.push_back(f.time_s());
}

void FieldMatOutput::write_moments(const FieldMoments& mo) {
  auto& m = *impl_;
  if (mo.mean.x != m.x || mo.mean.y != m.y)
    throw Error(m.path.string(), "mean field on another grid");
  const std::vector<double>* src[4] = {&mo.mean.u, &mo.mean.v, &mo.u_rms, &mo.v_rms};
  for (int q = 0; q < 4; ++q) {
    m.moments[q].clear();
    append_column_major(*src[q], m.x.size(), m.y.size(), m.moments[q]);
  }
  m.has_moments = true;
}

void FieldMatOutput::commit() {
  auto& m = *impl_;
  if (m.t.empty()) throw Error(m.path.string(), "no vector field to write");
  const std::size_t nx = m.x.size(), ny = m.y.size(), nt = m.t.size();
  MatWriter w(m.path, m.version, m.outputs);
  // x, y as MATPIV's meshgrid matrices, and their calibrated forms.
  std::vector<double> gx(nx * ny), gy(nx * ny), gxm(nx * ny), gym(nx * ny);
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < ny; ++j) {
      const std::size_t e = i * ny + j;
      gx[e] = m.x[i];
      gy[e] = m.y[j];
      const cv::Point2d mm = m.calibration.to_mm({m.x[i], m.y[j]});
      gxm[e] = mm.x;
      gym[e] = mm.y;
    }
  const std::vector<std::size_t> grid{ny, nx}, cube{ny, nx, nt};
  w.write(mat::kX, gx, grid);
  w.write(mat::kY, gy, grid);
  const char* names[7] = {mat::kU,    mat::kV,   mat::kSnr, mat::kPeak,
                          mat::kFlag, mat::kUmm, mat::kVmm};
  for (int q = 0; q < 7; ++q) w.write(names[q], m.series[q], cube);
  w.write(mat::kT, m.t, {1, nt});
  w.write(mat::kXmm, gxm, grid);
  w.write(mat::kYmm, gym, grid);
  w.write_text(mat::kCalibration, m.calibration.summary());
  if (m.has_moments) {
    const char* mn[4] = {mat::kUMean, mat::kVMean, mat::kURms, mat::kVRms};
    for (int q = 0; q < 4; ++q) w.write(mn[q], m.moments[q], grid);
  }
  w.commit();
}

}  // namespace gd::piv
