#include "piv/field_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "core/csv_reader.hpp"
#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/h5_file.hpp"
#include "core/mat_file.hpp"
#include "piv/field_names.hpp"
#include "piv/mat_output.hpp"

namespace gd::piv {

namespace fs = std::filesystem;

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// "mm_per_px=0.390000 fps=50.000000 origin_px=0,0 y_direction=down" (Calibration::summary).
Calibration parse_summary(const std::string& text) {
  Calibration c;
  std::istringstream in(text);
  std::string item;
  while (in >> item) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (v == "unknown") continue;
    if (k == "mm_per_px") c.mm_per_px = std::stod(v);
    if (k == "fps") c.fps = std::stod(v);
    if (k == "origin_px") {
      const auto comma = v.find(',');
      c.origin_px = {std::stod(v.substr(0, comma)), std::stod(v.substr(comma + 1))};
    }
    if (k == "y_direction") c.y_up = v == "up";
  }
  return c;
}

// The mean/ and rms/ groups of `--average all` (FieldH5Output::write_moments).
FieldMoments read_moments(const H5Reader& h5, const fs::path& path, const std::vector<double>& x,
                          const std::vector<double>& y, const Calibration& cal) {
  const std::string mean = std::string(names::kMeanGroup) + "/";
  const std::string rms = std::string(names::kRmsGroup) + "/";
  FieldMoments m;
  m.mean = VectorField(x, y);
  m.mean.calibration = cal;
  const std::size_t n = m.mean.size();
  const auto get = [&](const std::string& name) {
    if (!h5.has(name)) throw Error(path.string(), "no dataset '" + name + "'");
    auto d = h5.read<double>(name);
    if (d.size() != n) throw Error(path.string(), "dataset '" + name + "' does not match the grid");
    return d;
  };
  m.mean.u = get(mean + names::kU);
  m.mean.v = get(mean + names::kV);
  m.mean.snr = get(mean + names::kSnr);
  m.mean.peak = get(mean + names::kPeak);
  m.mean.u_sigma = get(mean + names::kUSigma);
  m.mean.v_sigma = get(mean + names::kVSigma);
  m.u_rms = get(rms + names::kU);
  m.v_rms = get(rms + names::kV);
  const auto fl = get(mean + names::kFlag), samples = get(mean + names::kSamples);
  for (std::size_t k = 0; k < n; ++k) {
    m.mean.flag[k] = static_cast<VectorFlag>(static_cast<int>(fl[k]));
    m.samples.push_back(static_cast<std::int32_t>(samples[k]));
  }
  if (h5.has_attribute(names::kMeanGroup, "frame_a"))
    m.mean.frame_a = static_cast<long>(h5.number_attribute(names::kMeanGroup, "frame_a"));
  if (h5.has_attribute(names::kMeanGroup, "frame_b"))
    m.mean.frame_b = static_cast<long>(h5.number_attribute(names::kMeanGroup, "frame_b"));
  if (h5.has_attribute("/", names::kAttrMeanFields))
    m.mean.averaged = static_cast<int>(h5.number_attribute("/", names::kAttrMeanFields));
  return m;
}

}  // namespace

FieldSeries read_field_h5(const fs::path& path) {
  if (!fs::exists(path)) throw Error(path.string(), "no such file");
  const H5Reader h5(path);
  for (const char* n : {names::kX, names::kY, names::kFrameA, names::kFrameB, names::kT, names::kU,
                        names::kV, names::kSnr, names::kPeak, names::kFlag})
    if (!h5.has(n)) throw Error(path.string(), std::string("no dataset '") + n + "'");
  FieldSeries s;
  s.tool = h5.has_attribute("/", kAttrTool) ? h5.string_attribute("/", kAttrTool) : "";
  s.version = h5.has_attribute("/", kAttrVersion) ? h5.string_attribute("/", kAttrVersion) : "";
  s.command_line =
      h5.has_attribute("/", kAttrCommand) ? h5.string_attribute("/", kAttrCommand) : "";
  if (h5.has_attribute("/", kAttrFootage)) s.footage = h5.string_attribute("/", kAttrFootage);
  if (h5.has_attribute("/", kAttrCalibration))
    s.calibration = Calibration::from_json(
        nlohmann::json::parse(h5.string_attribute("/", kAttrCalibration), nullptr, false),
        path.string());
  if (h5.has_attribute("/", names::kAttrSettings))
    s.settings =
        nlohmann::json::parse(h5.string_attribute("/", names::kAttrSettings), nullptr, false);
  const double separation = h5.has_attribute("/", names::kAttrFrameSeparation)
                                ? h5.number_attribute("/", names::kAttrFrameSeparation)
                                : 1.0;
  const auto x = h5.read<double>(names::kX), y = h5.read<double>(names::kY);
  const auto fa = h5.read<std::int64_t>(names::kFrameA), fb = h5.read<std::int64_t>(names::kFrameB);
  const auto t = h5.read<double>(names::kT);
  const auto u = h5.read<double>(names::kU), v = h5.read<double>(names::kV);
  const auto snr = h5.read<double>(names::kSnr), peak = h5.read<double>(names::kPeak);
  const auto flag = h5.read<std::uint8_t>(names::kFlag);
  // Files written before the uncertainty datasets lack them: NaN then.
  const bool has_sigma = h5.has(names::kUSigma) && h5.has(names::kVSigma);
  const auto us = has_sigma ? h5.read<double>(names::kUSigma) : std::vector<double>();
  const auto vs = has_sigma ? h5.read<double>(names::kVSigma) : std::vector<double>();
  if (has_sigma && (us.size() != u.size() || vs.size() != u.size()))
    throw Error(path.string(), "u_sigma/v_sigma do not match the grid");
  const std::size_t nt = fa.size(), n = x.size() * y.size();
  if (fb.size() != nt || t.size() != nt)
    throw Error(path.string(), "frame_a, frame_b and t differ in length (a truncated file?)");
  for (const auto* d : {&u, &v, &snr, &peak})
    if (d->size() != nt * n)
      throw Error(path.string(), "a per-vector dataset does not hold " + std::to_string(nt) +
                                     " fields of " + std::to_string(n) + " vectors");
  if (flag.size() != nt * n) throw Error(path.string(), "flag does not match the grid");
  if (nt == 0) throw Error(path.string(), "holds no vector field");
  // Files written before the derived datasets lack them: `derived` stays empty then.
  const bool has_derived = h5.has(names::kVorticity) && h5.has(names::kDivergence) &&
                           h5.has(names::kShearStrain) && h5.has(names::kSpeed) &&
                           h5.has(names::kSpeedMm);
  std::vector<std::vector<double>> der;
  if (has_derived)
    for (const char* name : {names::kVorticity, names::kDivergence, names::kShearStrain,
                             names::kSpeed, names::kSpeedMm}) {
      der.push_back(h5.read<double>(name));
      if (der.back().size() != nt * n)
        throw Error(path.string(), std::string("dataset '") + name + "' does not match the grid");
    }
  const bool per_second = has_derived && h5.has_attribute(names::kVorticity, "units") &&
                          h5.string_attribute(names::kVorticity, "units") == "1/s";
  for (std::size_t k = 0; k < nt; ++k) {
    VectorField f(x, y);
    const auto b = static_cast<std::ptrdiff_t>(k * n), e = b + static_cast<std::ptrdiff_t>(n);
    f.u.assign(u.begin() + b, u.begin() + e);
    f.v.assign(v.begin() + b, v.begin() + e);
    f.snr.assign(snr.begin() + b, snr.begin() + e);
    f.peak.assign(peak.begin() + b, peak.begin() + e);
    if (has_sigma) {
      f.u_sigma.assign(us.begin() + b, us.begin() + e);
      f.v_sigma.assign(vs.begin() + b, vs.begin() + e);
    }
    for (std::size_t i = 0; i < n; ++i) f.flag[i] = static_cast<VectorFlag>(flag[k * n + i]);
    f.calibration = s.calibration;
    f.frame_a = fa[k];
    f.frame_b = fb[k];
    f.frame_separation = separation;
    s.fields.push_back(std::move(f));
    s.t_s.push_back(t[k]);
    if (has_derived) {
      const auto slice = [&](const std::vector<double>& d) {
        return std::vector<double>(d.begin() + b, d.begin() + e);
      };
      DerivedFields d;
      d.vorticity = slice(der[0]);
      d.divergence = slice(der[1]);
      d.shear_strain = slice(der[2]);
      d.speed = slice(der[3]);
      d.speed_mm_s = slice(der[4]);
      d.per_second = per_second;
      s.derived.push_back(std::move(d));
    }
  }
  if (h5.has(names::kMeanGroup)) s.moments = read_moments(h5, path, x, y, s.calibration);
  return s;
}

FieldSeries read_field_csv(const fs::path& path) {
  const CsvTable csv = CsvTable::read(path);
  for (const char* c : names::kCsvColumns)
    if (!csv.has(c) && std::string(c) != names::kCsvUSigma && std::string(c) != names::kCsvVSigma)
      throw Error(path.string(), std::string("no column '") + c + "'");
  FieldSeries s;
  s.calibration = parse_summary(csv.comment("calibration"));
  const std::string tool = csv.comment("tool");
  s.tool = tool.substr(0, tool.find(' '));
  if (tool.find(' ') != std::string::npos) s.version = tool.substr(tool.find(' ') + 1);
  s.command_line = csv.comment("command");
  const auto& frame = csv.column("frame");
  const auto& t = csv.column("t_s");
  const auto& xs = csv.column("x_px");
  const auto& ys = csv.column("y_px");
  // The gradient columns name their unit; a file has one of the two forms, or none (older).
  std::string grad[3];
  bool has_derived = csv.has(names::kCsvSpeed) && csv.has(names::kCsvSpeedMm);
  bool per_second = false;
  for (int g = 0; g < 3; ++g) {
    const std::string s1 = names::csv_gradient_column(names::kCsvGradients[g], true);
    const std::string sf = names::csv_gradient_column(names::kCsvGradients[g], false);
    grad[g] = csv.has(s1) ? s1 : sf;
    per_second = csv.has(s1);
    has_derived = has_derived && csv.has(grad[g]);
  }
  // Fields are written one after another; a new field starts where `frame` changes.
  std::size_t start = 0;
  while (start < csv.rows()) {
    std::size_t end = start;
    while (end < csv.rows() && frame[end] == frame[start]) ++end;
    std::vector<double> gx, gy;
    for (std::size_t r = start; r < end; ++r) {
      if (std::find(gx.begin(), gx.end(), xs[r]) == gx.end()) gx.push_back(xs[r]);
      if (std::find(gy.begin(), gy.end(), ys[r]) == gy.end()) gy.push_back(ys[r]);
    }
    if (gx.size() * gy.size() != end - start)
      throw Error(path.string(), "field of frame " +
                                     std::to_string(static_cast<long>(frame[start])) +
                                     " is not a full grid (a half-written file?)");
    if (!s.fields.empty() && (gx != s.fields.front().x || gy != s.fields.front().y))
      throw Error(path.string(), "field of frame " +
                                     std::to_string(static_cast<long>(frame[start])) +
                                     " has another grid than the first (a half-written file?)");
    VectorField f(gx, gy);
    for (std::size_t r = start; r < end; ++r) {
      const std::size_t k = r - start;
      f.u[k] = csv.column("u_px")[r];
      f.v[k] = csv.column("v_px")[r];
      f.snr[k] = csv.column("snr")[r];
      f.peak[k] = csv.column("peak")[r];
      f.flag[k] = static_cast<VectorFlag>(static_cast<int>(csv.column("flag")[r]));
      if (csv.has(names::kCsvUSigma) && csv.has(names::kCsvVSigma)) {
        f.u_sigma[k] = csv.column(names::kCsvUSigma)[r];
        f.v_sigma[k] = csv.column(names::kCsvVSigma)[r];
      }
    }
    if (has_derived) {
      const auto rows = [&](const std::string& c) {
        const auto& col = csv.column(c);
        return std::vector<double>(col.begin() + static_cast<std::ptrdiff_t>(start),
                                   col.begin() + static_cast<std::ptrdiff_t>(end));
      };
      DerivedFields d;
      d.speed = rows(names::kCsvSpeed);
      d.speed_mm_s = rows(names::kCsvSpeedMm);
      d.vorticity = rows(grad[0]);
      d.divergence = rows(grad[1]);
      d.shear_strain = rows(grad[2]);
      d.per_second = per_second;
      s.derived.push_back(std::move(d));
    }
    f.calibration = s.calibration;
    f.frame_a = static_cast<long>(frame[start]);
    f.frame_b = f.frame_a + 1;
    s.t_s.push_back(t[start]);
    s.fields.push_back(std::move(f));
    start = end;
  }
  if (s.fields.empty()) throw Error(path.string(), "holds no vector field");
  return s;
}

FieldSeries read_field_mat(const fs::path& path) {
  const MatReader in(path);
  for (const char* n :
       {mat::kX, mat::kY, mat::kU, mat::kV, mat::kSnr, mat::kPeak, mat::kFlag, mat::kT})
    if (!in.has(n)) throw Error(path.string(), std::string("no variable '") + n + "'");
  const MatArray gx = in.read(mat::kX), gy = in.read(mat::kY);
  if (gx.dims.size() != 2 || gy.dims != gx.dims)
    throw Error(path.string(), "x and y are not ny×nx matrices of one size");
  const std::size_t ny = gx.dims[0], nx = gx.dims[1];
  std::vector<double> x(nx), y(ny);
  // Column-major: MATLAB (j, i) is element i ny + j.
  for (std::size_t i = 0; i < nx; ++i) x[i] = gx.data[i * ny];
  for (std::size_t j = 0; j < ny; ++j) y[j] = gy.data[j];
  std::vector<MatArray> data;
  std::size_t nt = 0;
  for (const char* n : {mat::kU, mat::kV, mat::kSnr, mat::kPeak, mat::kFlag}) {
    MatArray a = in.read(n);
    // MATLAB drops a trailing singleton: one field is ny×nx.
    const std::size_t t = a.dims.size() == 2 ? 1 : (a.dims.size() == 3 ? a.dims[2] : 0);
    if (a.dims.size() < 2 || a.dims.size() > 3 || a.dims[0] != ny || a.dims[1] != nx ||
        (!data.empty() && t != nt))
      throw Error(path.string(), std::string("variable '") + n + "' does not match the grid");
    nt = t;
    data.push_back(std::move(a));
  }
  const MatArray t = in.read(mat::kT);
  if (t.numel() != nt) throw Error(path.string(), "t does not hold one time per field");
  if (nt == 0) throw Error(path.string(), "holds no vector field");
  FieldSeries s;
  for (std::size_t k = 0; k < nt; ++k) {
    VectorField f(x, y);
    for (std::size_t i = 0; i < nx; ++i)
      for (std::size_t j = 0; j < ny; ++j) {
        const std::size_t m = (k * nx + i) * ny + j, e = j * nx + i;
        f.u[e] = data[0].data[m];
        f.v[e] = data[1].data[m];
        f.snr[e] = data[2].data[m];
        f.peak[e] = data[3].data[m];
        f.flag[e] = static_cast<VectorFlag>(static_cast<int>(data[4].data[m]));
      }
    f.frame_a = static_cast<long>(k);
    f.frame_b = static_cast<long>(k) + 1;
    s.fields.push_back(std::move(f));
    s.t_s.push_back(t.data[k]);
  }
  return s;
}

FieldSeries read_field(const fs::path& path) {
  const std::string e = lower_ext(path);
  if (e == ".csv") return read_field_csv(path);
  if (e == ".mat") return read_field_mat(path);
  return read_field_h5(path);
}

}  // namespace gd::piv
