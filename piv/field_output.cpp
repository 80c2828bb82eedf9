#include "piv/field_output.hpp"

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "piv/derived_fields.hpp"
#include "piv/field_names.hpp"

namespace gd::piv {

namespace {

std::vector<double> calibrated_velocity(const VectorField& f, bool x_component) {
  std::vector<double> out(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    const cv::Point2d w = f.calibration.velocity_mm_s({f.u[k], f.v[k]});
    out[k] = x_component ? w.x : w.y;
  }
  return out;
}

bool vector_in_mm(const VectorField& f) {
  return f.calibration.has_scale() && f.calibration.has_fps();
}

// (u, v, 0) per vector, row-major (ny, nx, 3): names::kVelocity.
std::vector<double> velocity_vectors(const VectorField& f) {
  const bool mm = vector_in_mm(f);
  std::vector<double> out(3 * f.size(), 0.0);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const cv::Point2d w =
        mm ? f.calibration.velocity_mm_s({f.u[k], f.v[k]}) : cv::Point2d(f.u[k], f.v[k]);
    out[3 * k] = w.x;
    out[3 * k + 1] = w.y;
  }
  return out;
}

}  // namespace

struct FieldH5Output::Impl {
  H5Writer h5;
  std::vector<double> x, y;
  H5Appender frame_a, frame_b, t, u, v, u_mm, v_mm, snr, peak, flag, u_sigma, v_sigma;
  H5Appender vorticity, divergence, shear, speed, speed_mm, velocity;
  Impl(const std::filesystem::path& path, const Provenance& prov, const VectorField& f)
      : h5(path, prov),
        x(f.x),
        y(f.y),
        frame_a(h5.appender<std::int64_t>(names::kFrameA, {}, "frame")),
        frame_b(h5.appender<std::int64_t>(names::kFrameB, {}, "frame")),
        t(h5.appender<double>(names::kT, {}, "s")),
        u(h5.appender<double>(names::kU, grid(f), "px/frame")),
        v(h5.appender<double>(names::kV, grid(f), "px/frame")),
        u_mm(h5.appender<double>(names::kUmm, grid(f), "mm/s")),
        v_mm(h5.appender<double>(names::kVmm, grid(f), "mm/s")),
        snr(h5.appender<double>(names::kSnr, grid(f), "1")),
        peak(h5.appender<double>(names::kPeak, grid(f), "1")),
        flag(h5.appender<std::uint8_t>(names::kFlag, grid(f), "1")),
        u_sigma(h5.appender<double>(names::kUSigma, grid(f), "px/frame")),
        v_sigma(h5.appender<double>(names::kVSigma, grid(f), "px/frame")),
        vorticity(h5.appender<double>(names::kVorticity, grid(f), gradient_units(f))),
        divergence(h5.appender<double>(names::kDivergence, grid(f), gradient_units(f))),
        shear(h5.appender<double>(names::kShearStrain, grid(f), gradient_units(f))),
        speed(h5.appender<double>(names::kSpeed, grid(f), "px/frame")),
        speed_mm(h5.appender<double>(names::kSpeedMm, grid(f), "mm/s")),
        velocity(h5.appender<double>(names::kVelocity, vector_grid(f),
                                     vector_in_mm(f) ? "mm/s" : "px/frame")) {}
  static H5Dims grid(const VectorField& f) {
    return {static_cast<unsigned long long>(f.ny()), static_cast<unsigned long long>(f.nx())};
  }
  static H5Dims vector_grid(const VectorField& f) {
    H5Dims d = grid(f);
    d.push_back(3);
    return d;
  }
};

FieldH5Output::FieldH5Output(const std::filesystem::path& path, const Provenance& prov,
                             const VectorField& first, const nlohmann::json& settings)
    : impl_(std::make_unique<Impl>(path, prov, first)) {
  auto& h5 = impl_->h5;
  h5.write(names::kX, first.x, "px");
  h5.write(names::kY, first.y, "px");
  std::vector<double> xmm(first.x.size()), ymm(first.y.size());
  for (std::size_t i = 0; i < xmm.size(); ++i)
    xmm[i] = first.calibration.to_mm({first.x[i], first.y.empty() ? 0.0 : first.y[0]}).x;
  for (std::size_t j = 0; j < ymm.size(); ++j)
    ymm[j] = first.calibration.to_mm({first.x.empty() ? 0.0 : first.x[0], first.y[j]}).y;
  h5.write(names::kXmm, xmm, "mm");
  h5.write(names::kYmm, ymm, "mm");
  h5.attribute("/", names::kAttrSettings, settings.dump());
  h5.attribute("/", names::kAttrFrameSeparation, first.frame_separation);
  h5.attribute("/", names::kAttrCoordinates,
               "x, y: image pixels, origin top-left, x right, y down, pixel centres at integer "
               "coordinates; u, v: displacement per source frame (+v downwards)");
  h5.attribute(names::kFlag, names::kAttrLegend, flag_legend());
}

FieldH5Output::~FieldH5Output() = default;

const std::filesystem::path& FieldH5Output::path() const {
  return impl_->h5.path();
}

void FieldH5Output::append(const VectorField& f) {
  auto& m = *impl_;
  if (f.x != m.x || f.y != m.y) throw Error(m.h5.path().string(), "field grid changed");
  const std::int64_t fa = f.frame_a, fb = f.frame_b;
  const double t = f.time_s();
  m.frame_a.append(std::span<const std::int64_t>(&fa, 1));
  m.frame_b.append(std::span<const std::int64_t>(&fb, 1));
  m.t.append(std::span<const double>(&t, 1));
  m.u.append(std::span<const double>(f.u));
  m.v.append(std::span<const double>(f.v));
  const auto umm = calibrated_velocity(f, true), vmm = calibrated_velocity(f, false);
  m.u_mm.append(std::span<const double>(umm));
  m.v_mm.append(std::span<const double>(vmm));
  m.snr.append(std::span<const double>(f.snr));
  m.peak.append(std::span<const double>(f.peak));
  std::vector<std::uint8_t> fl(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) fl[k] = static_cast<std::uint8_t>(f.flag[k]);
  m.flag.append(std::span<const std::uint8_t>(fl));
  m.u_sigma.append(std::span<const double>(f.u_sigma));
  m.v_sigma.append(std::span<const double>(f.v_sigma));
  const DerivedFields d = derive_fields(f);
  m.vorticity.append(std::span<const double>(d.vorticity));
  m.divergence.append(std::span<const double>(d.divergence));
  m.shear.append(std::span<const double>(d.shear_strain));
  m.speed.append(std::span<const double>(d.speed));
  m.speed_mm.append(std::span<const double>(d.speed_mm_s));
  m.velocity.append(std::span<const double>(velocity_vectors(f)));
  ++fields_;
}

void FieldH5Output::write_moments(const FieldMoments& mo) {
  auto& h5 = impl_->h5;
  const VectorField& f = mo.mean;
  if (f.x != impl_->x || f.y != impl_->y)
    throw Error(h5.path().string(), "mean field on another grid");
  const H5Dims dims = Impl::grid(f);
  const std::string mean = std::string(names::kMeanGroup) + "/";
  const std::string rms = std::string(names::kRmsGroup) + "/";
  const auto put = [&](const std::string& name, const std::vector<double>& data,
                       const std::string& units) {
    h5.write<double>(name, std::span<const double>(data), dims, units);
  };
  put(mean + names::kU, f.u, "px/frame");
  put(mean + names::kV, f.v, "px/frame");
  put(mean + names::kUmm, calibrated_velocity(f, true), "mm/s");
  put(mean + names::kVmm, calibrated_velocity(f, false), "mm/s");
  put(mean + names::kSnr, f.snr, "1");
  put(mean + names::kPeak, f.peak, "1");
  put(mean + names::kUSigma, f.u_sigma, "px/frame");
  put(mean + names::kVSigma, f.v_sigma, "px/frame");
  std::vector<std::uint8_t> fl(f.size());
  for (std::size_t k = 0; k < f.size(); ++k) fl[k] = static_cast<std::uint8_t>(f.flag[k]);
  h5.write<std::uint8_t>(mean + names::kFlag, std::span<const std::uint8_t>(fl), dims, "1");
  h5.attribute(mean + names::kFlag, names::kAttrLegend, flag_legend());
  h5.write<std::int32_t>(mean + names::kSamples, std::span<const std::int32_t>(mo.samples), dims,
                         "1");
  const DerivedFields d = derive_fields(f);
  put(mean + names::kVorticity, d.vorticity, gradient_units(f));
  put(mean + names::kDivergence, d.divergence, gradient_units(f));
  put(mean + names::kShearStrain, d.shear_strain, gradient_units(f));
  put(mean + names::kSpeed, d.speed, "px/frame");
  put(mean + names::kSpeedMm, d.speed_mm_s, "mm/s");
  h5.write<double>(mean + names::kVelocity, std::span<const double>(velocity_vectors(f)),
                   Impl::vector_grid(f), vector_in_mm(f) ? "mm/s" : "px/frame");
  // A fluctuation scales like a velocity (no offset), so the mm/s form is the plain factor.
  const double k_mm = f.calibration.has_scale() && f.calibration.has_fps()
                          ? f.calibration.mm_per_px * f.calibration.fps
                          : VectorField::kNaN;
  std::vector<double> urms_mm(mo.u_rms.size()), vrms_mm(mo.v_rms.size());
  for (std::size_t k = 0; k < urms_mm.size(); ++k) {
    urms_mm[k] = mo.u_rms[k] * k_mm;
    vrms_mm[k] = mo.v_rms[k] * k_mm;
  }
  put(rms + names::kU, mo.u_rms, "px/frame");
  put(rms + names::kV, mo.v_rms, "px/frame");
  put(rms + names::kUmm, urms_mm, "mm/s");
  put(rms + names::kVmm, vrms_mm, "mm/s");
  h5.attribute("/", names::kAttrMeanFields, static_cast<double>(f.averaged));
  h5.attribute(names::kMeanGroup, "frame_a", static_cast<double>(f.frame_a));
  h5.attribute(names::kMeanGroup, "frame_b", static_cast<double>(f.frame_b));
  has_moments_ = true;
}

void FieldH5Output::commit() {
  if (fields_ == 0) throw Error(impl_->h5.path().string(), "no vector field to write");
  impl_->h5.commit();
}

struct FieldCsvOutput::Impl {
  CsvWriter csv;
  long rows = 0;
  Impl(const std::filesystem::path& path, const Provenance& prov)
      : csv(path, prov, columns(prov.calibration.has_fps())) {}
  static std::vector<std::string> columns(bool per_second) {
    std::vector<std::string> c(std::begin(names::kCsvColumns), std::end(names::kCsvColumns));
    c.emplace_back(names::kCsvSpeed);
    c.emplace_back(names::kCsvSpeedMm);
    for (const char* g : names::kCsvGradients)
      c.push_back(names::csv_gradient_column(g, per_second));
    return c;
  }
};

FieldCsvOutput::FieldCsvOutput(const std::filesystem::path& path, const Provenance& prov)
    : impl_(std::make_unique<Impl>(path, prov)) {}
FieldCsvOutput::~FieldCsvOutput() = default;

void FieldCsvOutput::append(const VectorField& f) {
  const double t = f.time_s();
  const DerivedFields d = derive_fields(f);
  for (int j = 0; j < f.ny(); ++j)
    for (int i = 0; i < f.nx(); ++i) {
      const std::size_t k = f.index(i, j);
      const cv::Point2d mm = f.calibration.to_mm({f.x[i], f.y[j]});
      const cv::Point2d w = f.calibration.velocity_mm_s({f.u[k], f.v[k]});
      impl_->csv.row({static_cast<double>(f.frame_a),
                      t,
                      f.x[i],
                      f.y[j],
                      f.u[k],
                      f.v[k],
                      mm.x,
                      mm.y,
                      w.x,
                      w.y,
                      f.snr[k],
                      f.peak[k],
                      static_cast<double>(f.flag[k]),
                      f.u_sigma[k],
                      f.v_sigma[k],
                      d.speed[k],
                      d.speed_mm_s[k],
                      d.vorticity[k],
                      d.divergence[k],
                      d.shear_strain[k]});
      ++impl_->rows;
    }
}

void FieldCsvOutput::commit() {
  if (impl_->rows == 0) throw Error("csv", "no vectors to write");
  impl_->csv.commit();
}

}  // namespace gd::piv
