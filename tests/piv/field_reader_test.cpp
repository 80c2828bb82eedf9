// Round trip of the PIV field files: what FieldH5Output / FieldCsvOutput write, read_field_h5 /
// read_field_csv read back unchanged (through the shared names), and truncated files are errors.
#include <cmath>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "piv/field_names.hpp"
#include "piv/field_output.hpp"
#include "piv/field_reader.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::piv::VectorField;
using gd::piv::VectorFlag;

std::vector<VectorField> make_fields(int nx, int ny, int nt, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-5.0, 5.0);
  std::vector<double> x, y;
  for (int i = 0; i < nx; ++i) x.push_back(15.5 + 16.0 * i);
  for (int j = 0; j < ny; ++j) y.push_back(15.5 + 16.0 * j);
  std::vector<VectorField> out;
  for (int k = 0; k < nt; ++k) {
    VectorField f(x, y);
    f.calibration.mm_per_px = 0.39;
    f.calibration.fps = 50.0;
    f.calibration.origin_px = {10.0, 20.0};
    f.frame_a = 5 * k;
    f.frame_b = 5 * k + 5;
    f.frame_separation = 5.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int fl = static_cast<int>(rng() % 4);
      f.flag[i] = static_cast<VectorFlag>(fl);
      f.u[i] = fl >= 2 ? VectorField::kNaN : d(rng) / 3.0;
      f.v[i] = fl >= 2 ? VectorField::kNaN : d(rng) / 7.0;
      f.snr[i] = 1.0 + std::abs(d(rng));
      f.peak[i] = std::abs(d(rng)) / 5.0;
    }
    out.push_back(std::move(f));
  }
  return out;
}

void expect_same(const VectorField& a, const VectorField& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.flag[i], b.flag[i]) << i;
    if (std::isnan(a.u[i])) {
      EXPECT_TRUE(std::isnan(b.u[i]));
    } else {
      EXPECT_EQ(a.u[i], b.u[i]) << i;
      EXPECT_EQ(a.v[i], b.v[i]) << i;
    }
    EXPECT_EQ(a.snr[i], b.snr[i]);
    EXPECT_EQ(a.peak[i], b.peak[i]);
  }
  EXPECT_EQ(a.frame_a, b.frame_a);
}

gd::Provenance prov() {
  gd::Provenance p;
  p.tool = "piv";
  p.version = "test";
  p.command_line = "piv a b";
  p.calibration.mm_per_px = 0.39;
  p.calibration.fps = 50.0;
  p.calibration.origin_px = {10.0, 20.0};
  return p;
}

TEST(FieldReader, Hdf5RoundTripOfSeveralGridsAndFields) {
  for (auto [nx, ny, nt] : {std::tuple{4, 3, 1}, {7, 5, 3}, {1, 9, 4}}) {
    gd::test::TempDir tmp;
    const auto fields = make_fields(nx, ny, nt, static_cast<unsigned>(nx * 31 + nt));
    {
      gd::piv::FieldH5Output out(tmp / "f.h5", prov(), fields[0], {{"windows", {64, 32}}});
      for (const auto& f : fields) out.append(f);
      out.commit();
    }
    const auto s = gd::piv::read_field_h5(tmp / "f.h5");
    ASSERT_EQ(s.fields.size(), fields.size());
    EXPECT_EQ(s.tool, "piv");
    EXPECT_EQ(s.command_line, "piv a b");
    EXPECT_DOUBLE_EQ(s.calibration.mm_per_px, 0.39);
    EXPECT_DOUBLE_EQ(s.calibration.origin_px.y, 20.0);
    EXPECT_EQ(s.settings["windows"][1], 32);
    for (std::size_t k = 0; k < fields.size(); ++k) {
      expect_same(fields[k], s.fields[k]);
      EXPECT_EQ(s.fields[k].frame_b, fields[k].frame_b);
      EXPECT_DOUBLE_EQ(s.fields[k].frame_separation, 5.0);
      EXPECT_DOUBLE_EQ(s.t_s[k], fields[k].time_s());
    }
  }
}

TEST(FieldReader, CsvRoundTripAndHalfWrittenFiles) {
  gd::test::TempDir tmp;
  const auto fields = make_fields(6, 4, 3, 11);
  {
    gd::piv::FieldCsvOutput out(tmp / "f.csv", prov());
    for (const auto& f : fields) out.append(f);
    out.commit();
  }
  const auto s = gd::piv::read_field(tmp / "f.csv");
  ASSERT_EQ(s.fields.size(), 3u);
  EXPECT_DOUBLE_EQ(s.calibration.mm_per_px, 0.39);
  EXPECT_DOUBLE_EQ(s.calibration.fps, 50.0);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    expect_same(fields[k], s.fields[k]);
    EXPECT_DOUBLE_EQ(s.t_s[k], fields[k].time_s());
  }
  // Cut in the middle of a row: an error naming the file and the line.
  std::ifstream in(tmp / "f.csv");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  {
    std::ofstream cut(tmp / "cut.csv");
    cut << text.substr(0, text.size() / 2);
  }
  try {
    (void)gd::piv::read_field(tmp / "cut.csv");
    FAIL() << "a half-written CSV was read";
  } catch (const gd::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.csv"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)gd::piv::read_field(tmp / "absent.h5"), gd::Error);
}

}  // namespace
