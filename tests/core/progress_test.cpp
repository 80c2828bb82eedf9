#include "core/progress.hpp"

#include <sstream>

#include "tests/support/test_support.hpp"

namespace {

int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Progress, LogModePrintsAboutEveryTenPercent) {
  std::ostringstream out;
  {
    gd::Progress p("piv", 200, false, "pairs", out, false);
    for (int i = 0; i < 200; ++i) p.advance();
    p.finish();
  }
  const std::string s = out.str();
  EXPECT_EQ(count_lines(s), 10) << s;  // 10 %, ..., 90 % and the final line
  EXPECT_NE(s.find("piv: 50% (100/200)"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA"), std::string::npos);
  EXPECT_NE(s.find("pairs/s"), std::string::npos);
  EXPECT_NE(s.find("100% (200/200)"), std::string::npos);
}

TEST(Progress, QuietPrintsNothing) {
  std::ostringstream out;
  gd::Progress p("piv", 10, true, "pairs", out, true);
  for (int i = 0; i < 10; ++i) p.advance();
  p.finish();
  EXPECT_TRUE(out.str().empty());
}

TEST(Progress, TerminalModeRedrawsOneLine) {
  std::ostringstream out;
  gd::Progress p("sim", 0, false, "steps", out, true);
  p.advance(5);
  p.finish();
  EXPECT_EQ(out.str().front(), '\r');
  EXPECT_EQ(count_lines(out.str()), 1);
  EXPECT_NE(out.str().find("5 steps"), std::string::npos);
}

TEST(Progress, Durations) {
  EXPECT_EQ(gd::format_duration(12.4), "12s");
  EXPECT_EQ(gd::format_duration(185), "3m05s");
  EXPECT_EQ(gd::format_duration(3720), "1h02m");
}

}  // namespace
