#include "core/h5_file.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

gd::Provenance prov() {
  gd::Provenance p;
  p.tool = "piv";
  p.version = "0.1.0+test";
  p.command_line = "piv a.png b.png -o f.h5";
  p.calibration.mm_per_px = 0.39;
  p.calibration.fps = 50;
  p.extra["scenario"] = "[bed]\nwidth_mm = 400\n";
  return p;
}

TEST(H5File, DatasetsUnitsAndProvenanceRoundTrip) {
  TempDir tmp;
  const std::vector<double> u{1.5, -2.25, 3.0, 4.0, 5.0, 6.0};
  const std::vector<std::uint8_t> mask{0, 1, 1, 0};
  {
    gd::H5Writer w(tmp / "f.h5", prov());
    w.write<double>("fields/u", u, {2, 3}, "px/frame");
    w.write("mask", mask, "1");
    w.attribute("fields/u", "note", "first field");
    w.attribute("/", "pairs", 1.0);
    EXPECT_FALSE(fs::exists(tmp / "f.h5"));
    w.commit();
  }
  gd::H5Reader r(tmp / "f.h5");
  EXPECT_EQ(r.dims("fields/u"), (gd::H5Dims{2, 3}));
  EXPECT_EQ(r.read<double>("fields/u"), u);
  EXPECT_EQ(r.read<std::uint8_t>("mask"), mask);
  EXPECT_EQ(r.read<float>("fields/u")[1], -2.25f);  // converted on read
  EXPECT_EQ(r.string_attribute("fields/u", "units"), "px/frame");
  EXPECT_EQ(r.string_attribute("fields/u", "note"), "first field");
  EXPECT_EQ(r.string_attribute("/", gd::kAttrTool), "piv");
  EXPECT_EQ(r.string_attribute("/", gd::kAttrVersion), "0.1.0+test");
  EXPECT_EQ(r.string_attribute("/", gd::kAttrCommand), "piv a.png b.png -o f.h5");
  EXPECT_DOUBLE_EQ(r.number_attribute("/", gd::kAttrMmPerPx), 0.39);
  EXPECT_DOUBLE_EQ(r.number_attribute("/", gd::kAttrFps), 50);
  EXPECT_EQ(nlohmann::json::parse(r.string_attribute("/", gd::kAttrCalibration))["mm_per_px"],
            0.39);
  EXPECT_EQ(r.string_attribute("/", "scenario"), "[bed]\nwidth_mm = 400\n");
  EXPECT_DOUBLE_EQ(r.number_attribute("/", "pairs"), 1.0);
  EXPECT_FALSE(r.has("fields/v"));
  EXPECT_FALSE(r.has("nogroup/v"));
}

TEST(H5File, AppenderGrowsRowByRow) {
  TempDir tmp;
  {
    gd::H5Writer w(tmp / "s.h5", prov());
    auto a = w.appender<float>("u", {2, 2}, "px/frame");
    for (int k = 0; k < 5; ++k) {
      const std::vector<float> row{float(k), float(k) + 0.5f, float(-k), 1.0f};
      a.append<float>(row);
    }
    EXPECT_THROW(a.append<float>(std::vector<float>{1.0f}), gd::Error);
    EXPECT_THROW(a.append<double>(std::vector<double>{1, 2, 3, 4}), gd::Error);
    w.commit();
  }
  gd::H5Reader r(tmp / "s.h5");
  EXPECT_EQ(r.dims("u"), (gd::H5Dims{5, 2, 2}));
  const auto v = r.read<float>("u");
  EXPECT_EQ(v[4 * 4 + 1], 4.5f);
  EXPECT_EQ(v[4 * 4 + 2], -4.0f);
}

TEST(H5File, LargeDatasetsAreCompressedAndExact) {
  TempDir tmp;
  std::vector<std::int32_t> big(100000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::int32_t>(i % 97);
  {
    gd::H5Writer w(tmp / "b.h5", prov());
    w.write("big", big, "1");
    w.commit();
  }
  EXPECT_LT(fs::file_size(tmp / "b.h5"), big.size() * 4 / 2);
  EXPECT_EQ(gd::H5Reader(tmp / "b.h5").read<std::int32_t>("big"), big);
}

TEST(H5File, CopyTakesAGroupWithItsAttributesAndData) {
  TempDir tmp;
  std::vector<float> big(50000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = 0.5f * static_cast<float>(i % 101);
  {
    gd::H5Writer w(tmp / "a.h5", prov());
    w.write("snap/000001/x", big, "m");
    w.write("snap/000001/n", std::vector<std::int32_t>{3, 4}, "1");
    w.attribute("snap/000001", "time", 0.25);
    w.commit();
  }
  const gd::H5Reader a(tmp / "a.h5");
  {
    gd::H5Writer w(tmp / "b.h5", prov());
    w.copy(a, "snap/000001");  // the parent group is created
    EXPECT_THROW(w.copy(a, "snap/000002"), gd::Error);
    w.commit();
  }
  const gd::H5Reader b(tmp / "b.h5");
  EXPECT_EQ(b.read<float>("snap/000001/x"), big);
  EXPECT_EQ(b.string_attribute("snap/000001/x", "units"), "m");
  EXPECT_EQ(b.read<std::int32_t>("snap/000001/n"), (std::vector<std::int32_t>{3, 4}));
  EXPECT_DOUBLE_EQ(b.number_attribute("snap/000001", "time"), 0.25);
  EXPECT_LT(fs::file_size(tmp / "b.h5"), big.size() * 4 / 2);  // still compressed
}

TEST(H5File, UncommittedWriterLeavesNothing) {
  TempDir tmp;
  {
    gd::H5Writer w(tmp / "x.h5", prov());
    w.write("a", std::vector<double>{1, 2}, "m");
  }
  EXPECT_TRUE(gd::test::list_files(tmp.path()).empty());
}

TEST(H5File, ReaderErrorsNameTheFile) {
  TempDir tmp;
  try {
    gd::H5Reader r(tmp / "missing.h5");
    FAIL();
  } catch (const gd::Error& e) {
    EXPECT_NE(e.where().find("missing.h5"), std::string::npos);
  }
  std::ofstream(tmp / "text.h5") << "hello";
  EXPECT_THROW(gd::H5Reader(tmp / "text.h5"), gd::Error);
}

}  // namespace
