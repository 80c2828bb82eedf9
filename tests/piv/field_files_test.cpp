// The files people open: the XDMF sidecar (well-formed XML naming datasets that exist in the
// HDF5 with the dimensions it states, its vectors read by a second reader), the MATLAB MAT-file
// in versions 5 and 7.3 (column-major layout, read back by us and by a second reader) and the
// derived fields read back as written, from HDF5 and CSV.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/mat_file.hpp"
#include "piv/derived_fields.hpp"
#include "piv/field_reader.hpp"
#include "piv/field_xdmf.hpp"
#include "piv/mat_output.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s.append(p.string());
  s.push_back('\'');
  return s;
}

// `frames` frames of tracers in solid-body rotation, written as f0.png, f1.png, ...
void write_frames(const fs::path& dir, int frames, cv::Size size, std::uint64_t seed) {
  ParticleImageGenerator g(test::default_particles(size, seed));
  const cv::Point2d c(size.width / 2.0, size.height / 2.0);
  for (int k = 0; k < frames; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "f%d.png", k);
    cv::imwrite((dir / name).string(), g.render());
    g.advance([&](cv::Point2d p) { return cv::Point2d(-0.02 * (p.y - c.y), 0.02 * (p.x - c.x)); });
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

H5Dims parse_dims(const std::string& text) {
  H5Dims d;
  std::istringstream in(text);
  unsigned long long v = 0;
  while (in >> v) d.push_back(v);
  return d;
}

struct Case {
  int frames;
  cv::Size size;
  std::string flags;
  bool mean;
};

class FieldFiles : public ::testing::TestWithParam<Case> {};

TEST_P(FieldFiles, XdmfNamesDatasetsThatExist) {
  const Case c = GetParam();
  gd::test::TempDir d;
  write_frames(d.path(), c.frames, c.size, 21);
  const auto r = gd::test::run_command(gd::test::tool("piv").string() + " " + q(d / "f%d.png") +
                                       " -o " + q(d / "field.h5") + " --quiet " + c.flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path xdmf = d / "field.xdmf";
  ASSERT_TRUE(fs::exists(xdmf));
  EXPECT_EQ(xdmf, xdmf_path_for(d / "field.h5"));
  if (std::system("command -v xmllint >/dev/null 2>&1") == 0) {
    const auto lint = gd::test::run_command("xmllint --noout " + q(xdmf));
    EXPECT_EQ(lint.exit_code, 0) << lint.err;
  }
  const std::string text = slurp(xdmf);
  H5Reader h5(d / "field.h5");
  std::vector<std::string> listed;
  const XdmfFieldFile back = read_field_xdmf(xdmf, &listed);
  EXPECT_EQ(back.h5_name, "field.h5");
  EXPECT_EQ(H5Dims{static_cast<unsigned long long>(back.nx)}, h5.dims("x"));
  EXPECT_EQ(H5Dims{static_cast<unsigned long long>(back.ny)}, h5.dims("y"));
  EXPECT_EQ(back.calibrated, c.flags.find("--scale") != std::string::npos);
  EXPECT_EQ(back.moments, c.mean);
  for (const auto& ds : listed) EXPECT_TRUE(h5.has(ds)) << ds;
  const auto t = h5.read<double>("t");
  const std::size_t nt = t.size();
  ASSERT_EQ(nt, static_cast<std::size_t>(c.frames - 1));
  // Every HDF item names a dataset of field.h5 with exactly the stated dimensions.
  const std::regex item(
      R"re(<DataItem Dimensions="([0-9 ]+)"[^>]*Format="HDF">([^<:]+):/([^<]+)</DataItem>)re");
  std::set<std::string> named;
  std::size_t items = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator();
       ++it) {
    ++items;
    const std::string file = (*it)[2], ds = (*it)[3];
    EXPECT_EQ(file, "field.h5");
    ASSERT_TRUE(h5.has(ds)) << ds;
    EXPECT_EQ(h5.dims(ds), parse_dims((*it)[1])) << ds;
    named.insert(ds);
  }
  EXPECT_GT(items, 0u);
  for (const auto& ds : xdmf_field_datasets()) EXPECT_TRUE(named.count(ds)) << ds;
  EXPECT_EQ(named.count("mean/u") == 1, c.mean);
  if (c.mean) {
    for (const auto& ds : xdmf_mean_datasets()) EXPECT_TRUE(named.count(ds)) << ds;
  }
  // One grid per field, at the field's time; the hyperslab of field k starts at k.
  for (std::size_t k = 0; k < nt; ++k) {
    // (snprintf, not operator+: GCC 12 warns falsely on `"x" + std::to_string(k)`.)
    char grid[64], slab[64];
    std::snprintf(grid, sizeof grid, "<Grid Name=\"field_%zu\"", k);
    std::snprintf(slab, sizeof slab, ">%zu 0 0 1 1 1 1 ", k);
    EXPECT_NE(text.find(grid), std::string::npos);
    EXPECT_NE(text.find(slab), std::string::npos);
  }
  const std::regex time(R"re(<Time Value="([^"]+)"/>)re");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), time); it != std::sregex_iterator();
       ++it)
    times.push_back(std::stod((*it)[1]));
  ASSERT_EQ(times.size(), nt);
  EXPECT_EQ(back.times, times);
  for (std::size_t k = 0; k < nt; ++k)
    EXPECT_DOUBLE_EQ(times[k], std::isfinite(t[k]) ? t[k] : static_cast<double>(k));

  // A second reader (Python's XML parser and h5py, tests/piv/xdmf_vectors.py) finds each grid's
  // Vector attribute, the (u, v, 0) that ParaView's Glyph filter draws, and checks it against
  // the grid's scalar u and v (mm/s when calibrated in time and space, else px/frame).
  if (gd::test::run_command("/usr/bin/python3 -c 'import h5py' 2>/dev/null").exit_code != 0)
    GTEST_SKIP() << "no h5py for /usr/bin/python3 (python3-h5py, scripts/install-deps): the "
                    "second reader of the XDMF vectors did not run";
  const auto second = gd::test::run_command(
      "/usr/bin/python3 " + q(gd::test::source_dir() / "tests/piv/xdmf_vectors.py") + " " +
      q(xdmf));
  EXPECT_EQ(second.exit_code, 0) << second.out << second.err;
  EXPECT_NE(second.out.find("ok " + std::to_string(nt + (c.mean ? 1 : 0)) + "\n"),
            std::string::npos)
      << second.out;
  const bool mm = c.flags.find("--fps") != std::string::npos;
  EXPECT_NE(second.out.find(mm ? "units=mm/s" : "units=px/frame"), std::string::npos) << second.out;
}

// `-o field.mat` in both versions (through matio): MATPIV's variables and ours, column-major
// ny×nx(×nt), equal to the HDF5 output of the same run; read back by read_field_mat and, as a
// second reader, by scipy.io.loadmat (v5) or h5py (v7.3) in tests/piv/mat_second_reader.py.
TEST_P(FieldFiles, MatFileLayout) {
  const Case c = GetParam();
  gd::test::TempDir d;
  write_frames(d.path(), c.frames, c.size, 22);
  for (const std::string version : {"5", "7.3"}) {
    const fs::path matf = d / ("field-" + version + ".mat");
    const auto r = gd::test::run_command(gd::test::tool("piv").string() + " " + q(d / "f%d.png") +
                                         " -o " + q(d / "field.h5") + " -o " + q(matf) +
                                         " --mat-version " + version + " --quiet " + c.flags);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const FieldSeries s = read_field_h5(d / "field.h5");
    const std::string bytes = slurp(matf);
    ASSERT_GT(bytes.size(), 128u);
    EXPECT_EQ(bytes.rfind(version == "5" ? "MATLAB 5.0 MAT-file" : "MATLAB 7.3 MAT-file", 0), 0u)
        << bytes.substr(0, 116);
    const MatReader m(matf);
    EXPECT_EQ(m.version(), parse_mat_version(version));
    const std::size_t nx = s.fields[0].x.size(), ny = s.fields[0].y.size(), nt = s.fields.size();
    const H5Reader h5(d / "field.h5");
    const auto umm = h5.read<double>("u_mm_s");
    for (const char* name :
         {mat::kX, mat::kY, mat::kU, mat::kV, mat::kSnr, mat::kPeak, mat::kFlag, mat::kUmm}) {
      const MatArray a = m.read(name);
      const std::string n(name);
      const bool grid = n == mat::kX || n == mat::kY;
      const std::vector<std::size_t> want_dims =
          grid ? std::vector<std::size_t>{ny, nx} : std::vector<std::size_t>{ny, nx, nt};
      EXPECT_EQ(a.dims, want_dims) << name;
      for (std::size_t k = 0; k < (grid ? 1 : nt); ++k) {
        const VectorField& f = s.fields[k];
        for (std::size_t i = 0; i < nx; ++i)
          for (std::size_t j = 0; j < ny; ++j) {
            const double got = a.data[(k * nx + i) * ny + j];
            const std::size_t e = f.index(static_cast<int>(i), static_cast<int>(j));
            const double want = n == mat::kX      ? f.x[i]
                                : n == mat::kY    ? f.y[j]
                                : n == mat::kU    ? f.u[e]
                                : n == mat::kV    ? f.v[e]
                                : n == mat::kSnr  ? f.snr[e]
                                : n == mat::kPeak ? f.peak[e]
                                : n == mat::kUmm  ? umm[k * nx * ny + e]
                                                  : static_cast<double>(f.flag[e]);
            if (std::isnan(want))
              EXPECT_TRUE(std::isnan(got)) << name;
            else
              EXPECT_EQ(got, want) << name << " " << k << " " << i << " " << j;
          }
      }
    }
    EXPECT_EQ(m.read(mat::kT).dims, (std::vector<std::size_t>{1, nt}));
    EXPECT_EQ(m.read_text(mat::kCalibration), s.calibration.summary());
    // read_field_mat gives back what the HDF5 holds.
    const FieldSeries back = read_field(matf);
    ASSERT_EQ(back.fields.size(), s.fields.size());
    for (std::size_t k = 0; k < nt; ++k) {
      const VectorField &a = s.fields[k], &b = back.fields[k];
      EXPECT_EQ(a.x, b.x);
      EXPECT_EQ(a.y, b.y);
      EXPECT_EQ(a.flag, b.flag);
      for (std::size_t e = 0; e < a.size(); ++e)
        if (has_value(a.flag[e])) {
          EXPECT_EQ(a.u[e], b.u[e]);
          EXPECT_EQ(a.v[e], b.v[e]);
        }
      if (std::isfinite(s.t_s[k])) {
        EXPECT_EQ(back.t_s[k], s.t_s[k]);
      }
    }
    // --average all: the mean and RMS as ny×nx matrices, as the HDF5's mean/ and rms/.
    EXPECT_EQ(s.moments.has_value(), c.mean);
    EXPECT_EQ(m.has(mat::kUMean), c.mean);
    if (s.moments) {
      for (const auto& [name, want] :
           {std::pair{mat::kUMean, &s.moments->mean.u}, std::pair{mat::kVMean, &s.moments->mean.v},
            std::pair{mat::kURms, &s.moments->u_rms}, std::pair{mat::kVRms, &s.moments->v_rms}}) {
        const MatArray a = m.read(name);
        EXPECT_EQ(a.dims, (std::vector<std::size_t>{ny, nx}));
        for (std::size_t i = 0; i < nx; ++i)
          for (std::size_t j = 0; j < ny; ++j) {
            const double w = (*want)[j * nx + i], g = a.data[i * ny + j];
            EXPECT_TRUE(std::isnan(w) ? std::isnan(g) : g == w) << name << " " << i << "," << j;
          }
      }
    }
    // A second reader, not matio: scipy.io.loadmat (v5) or h5py (v7.3).
    if (gd::test::run_command("/usr/bin/python3 -c 'import h5py, scipy.io' 2>/dev/null")
            .exit_code != 0) {
      GTEST_SKIP() << "no h5py and scipy for /usr/bin/python3 (python3-h5py, python3-scipy: "
                      "scripts/install-deps installs them): the second reader did not run";
    }
    const auto second = gd::test::run_command(
        "/usr/bin/python3 " + q(gd::test::source_dir() / "tests/piv/mat_second_reader.py") + " " +
        q(matf) + " " + q(d / "field.h5"));
    EXPECT_EQ(second.exit_code, 0) << second.out << second.err;
    EXPECT_NE(second.out.find("ok " + version + " 12"), std::string::npos) << second.out;
  }
  EXPECT_THROW((void)read_field_mat(d / "field.h5"), Error);  // not a MAT-file
}

// What the files hold is what derive_fields gives for the fields they hold, from HDF5 and CSV.
TEST_P(FieldFiles, DerivedFieldsReadBack) {
  const Case c = GetParam();
  gd::test::TempDir d;
  write_frames(d.path(), c.frames, c.size, 23);
  const auto r = gd::test::run_command(gd::test::tool("piv").string() + " " + q(d / "f%d.png") +
                                       " -o " + q(d / "field.h5") + " --csv " + q(d / "field.csv") +
                                       " --quiet " + c.flags);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& file : {d / "field.h5", d / "field.csv"}) {
    const FieldSeries s = read_field(file);
    ASSERT_EQ(s.derived.size(), s.fields.size()) << file;
    for (std::size_t k = 0; k < s.fields.size(); ++k) {
      const DerivedFields want = derive_fields(s.fields[k]);
      const DerivedFields& got = s.derived[k];
      EXPECT_EQ(got.per_second, want.per_second);
      std::size_t finite = 0;
      for (std::size_t i = 0; i < want.vorticity.size(); ++i) {
        for (const auto& [a, b] :
             {std::pair{&got.vorticity, &want.vorticity},
              std::pair{&got.divergence, &want.divergence},
              std::pair{&got.shear_strain, &want.shear_strain}, std::pair{&got.speed, &want.speed},
              std::pair{&got.speed_mm_s, &want.speed_mm_s}}) {
          if (std::isnan((*b)[i])) {
            EXPECT_TRUE(std::isnan((*a)[i]));
          } else {
            EXPECT_DOUBLE_EQ((*a)[i], (*b)[i]) << file;
          }
        }
        finite += std::isfinite(want.vorticity[i]);
      }
      EXPECT_GT(finite, 0u);
      // Solid-body rotation at 0.02 rad/frame: ω = 0.04 /frame (×fps in 1/s; its sign turns
      // with --y-up), the median of the measured field close to it.
      std::vector<double> w;
      for (double v : got.vorticity)
        if (std::isfinite(v)) w.push_back(v);
      std::nth_element(w.begin(), w.begin() + w.size() / 2, w.end());
      const double per = (got.per_second ? 50.0 : 1.0) *
                         (c.flags.find("--y-up") != std::string::npos ? -1.0 : 1.0);
      EXPECT_NEAR(w[w.size() / 2], 0.04 * per, 0.004 * std::abs(per)) << file;
    }
  }
  H5Reader h5(d / "field.h5");
  EXPECT_EQ(h5.string_attribute("vorticity", "units"),
            c.flags.find("--fps") != std::string::npos ? "1/s" : "1/frame");
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  static const char* const names[] = {"PairUncalibrated", "AverageAll", "YUp"};
  return names[info.index];
}

INSTANTIATE_TEST_SUITE_P(
    Cases, FieldFiles,
    ::testing::Values(Case{2, {160, 128}, "", false},
                      Case{4, {192, 160}, "--scale 0.2 --fps 50 --average all", true},
                      Case{3, {128, 192}, "--scale 0.2 --fps 50 --y-up", false}),
    case_name);

}  // namespace
}  // namespace gd::piv
