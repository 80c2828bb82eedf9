#include "core/gnuplot.hpp"

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace {

using gd::test::TempDir;

TEST(Gnuplot, RendersAPngAtomically) {
  TempDir tmp;
  std::vector<double> x{0, 1, 2, 3}, y{0, 1, 4, 9};
  gd::GnuplotFigure fig(400, 300);
  fig.data("d", {x, y});
  fig << "set xlabel 'y_h [mm]'"
      << "plot $d using 1:2 with linespoints title 'alpha'";
  fig.render_png(tmp / "p.png");
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  EXPECT_EQ(img.cols, 400);
  EXPECT_EQ(img.rows, 300);
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{"p.png"});
}

TEST(Gnuplot, ScriptErrorsAreReportedWithoutOutput) {
  TempDir tmp;
  gd::GnuplotFigure fig;
  fig << "plot $nothing using 1:2";
  EXPECT_THROW(fig.render_png(tmp / "bad.png"), gd::Error);
  EXPECT_TRUE(gd::test::list_files(tmp.path()).empty());
}

}  // namespace
