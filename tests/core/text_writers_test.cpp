#include <fstream>
#include <sstream>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(CsvWriter, CommentHeaderThenUnitNamedColumns) {
  TempDir tmp;
  gd::Provenance p;
  p.tool = "track";
  p.version = "v";
  p.command_line = "track x.avi";
  p.calibration.mm_per_px = 0.2056;
  p.calibration.fps = 130;
  gd::CsvWriter w(tmp / "e.csv", p, {"frame", "t_s", "x_mm"});
  w.row({3, 0.5, std::numeric_limits<double>::quiet_NaN()});
  w.row({4, 1.0 / 3.0, -2.5});
  EXPECT_THROW(w.row({1, 2}), gd::Error);
  EXPECT_FALSE(fs::exists(tmp / "e.csv"));
  w.commit();
  const std::string text = slurp(tmp / "e.csv");
  EXPECT_NE(text.find("# tool: track v\n"), std::string::npos);
  EXPECT_NE(text.find("# calibration: mm_per_px=0.205600 fps=130.000000"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\nframe,t_s,x_mm\n3,0.5,nan\n4,0.3333333333333333,-2.5\n"),
            std::string::npos)
      << text;
}

TEST(JsonWriter, AddsProvenanceAndReadsBack) {
  TempDir tmp;
  gd::Provenance p;
  p.tool = "track";
  p.calibration.fps = 50;
  gd::write_json(tmp / "s.json", {{"alpha_asym_deg", 61.5}}, p);
  const auto j = gd::read_json(tmp / "s.json");
  EXPECT_EQ(j["alpha_asym_deg"], 61.5);
  EXPECT_EQ(j["provenance"]["tool"], "track");
  EXPECT_EQ(j["provenance"]["calibration"]["fps"], 50.0);
  EXPECT_TRUE(j["provenance"]["calibration"]["mm_per_px"].is_null());
  std::ofstream(tmp / "bad.json") << "{ nope";
  EXPECT_THROW(gd::read_json(tmp / "bad.json"), gd::Error);
}

TEST(FormatNumber, ShortestRoundTrip) {
  EXPECT_EQ(gd::format_number(2.0), "2");
  EXPECT_EQ(gd::format_number(0.1), "0.1");
  EXPECT_EQ(gd::format_number(-1e-7), "-1e-07");
  EXPECT_EQ(std::stod(gd::format_number(M_PI)), M_PI);
}

}  // namespace
