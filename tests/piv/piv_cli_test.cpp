// The `piv` command as users and scripts run it: outputs and their layout, sequences, and the
// error contract (clear message, exit code, nothing left under an output's name).
#include <cmath>
#include <fstream>
#include <tuple>

#include <opencv2/imgcodecs.hpp>

#include "core/frame_source.hpp"
#include "core/h5_file.hpp"
#include "core/number_text.hpp"
#include "tests/piv/csv_table.hpp"
#include "tests/piv/piv_test_helpers.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv::test {
namespace {

using gd::test::list_files;
using gd::test::run_command;
using gd::test::TempDir;

std::string piv() {
  return gd::test::tool("piv").string();
}

void write_pair(const TempDir& dir, cv::Point2d shift, cv::Size size = {256, 192}) {
  const DisplacementField f = [shift](cv::Point2d) { return shift; };
  const Pair p = make_pair_images(default_particles(size, 5), f);
  cv::imwrite((dir / "a.png").string(), p.a);
  cv::imwrite((dir / "b.png").string(), p.b);
}

// Shell-quoted path. (Appending, not `"'" + s + "'"`: GCC 12 warns falsely on that.)
std::string q(const std::filesystem::path& p) {
  std::string s(1, '\'');
  s.append(p.string());
  s.push_back('\'');
  return s;
}

TEST(PivCli, PairToHdf5CsvAndPlot) {
  TempDir d;
  write_pair(d, {2.5, -1.25});
  const auto r = run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") + " -o " +
                             q(d / "f.h5") + " --csv " + q(d / "f.csv") + " --plot " +
                             q(d / "f.png") + " --scale 0.2 --fps 100 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
  H5Reader h5(d / "f.h5");
  EXPECT_EQ(h5.string_attribute("/", kAttrTool), "piv");
  EXPECT_NE(h5.string_attribute("/", "piv_settings").find("\"windows_px\":[64,64,32,32]"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(h5.number_attribute("/", kAttrMmPerPx), 0.2);
  // 256x192 with 32 px windows at 16 px steps: 15 x 11 vectors, one field.
  EXPECT_EQ(h5.dims("x"), (H5Dims{15}));
  EXPECT_EQ(h5.dims("y"), (H5Dims{11}));
  for (const char* name : {"u", "v", "u_mm_s", "v_mm_s", "snr", "peak", "flag"})
    EXPECT_EQ(h5.dims(name), (H5Dims{1, 11, 15})) << name;
  EXPECT_EQ(h5.dims("frame_a"), (H5Dims{1}));
  EXPECT_EQ(h5.string_attribute("u", "units"), "px/frame");
  EXPECT_EQ(h5.string_attribute("u_mm_s", "units"), "mm/s");
  EXPECT_TRUE(h5.has_attribute("flag", "legend"));
  const auto x = h5.read<double>("x"), u = h5.read<double>("u"), umm = h5.read<double>("u_mm_s");
  const auto flag = h5.read<int>("flag");
  EXPECT_DOUBLE_EQ(x[0], 15.5);
  std::vector<double> uv;
  for (std::size_t k = 0; k < u.size(); ++k)
    if (flag[k] == 0) {
      uv.push_back(u[k]);
      EXPECT_NEAR(umm[k], u[k] * 0.2 * 100, 1e-9);
    }
  EXPECT_GT(uv.size(), 0.9 * u.size());
  EXPECT_NEAR(median(uv), 2.5, 0.02);

  const Table csv = read_csv((d / "f.csv").string());
  EXPECT_EQ(csv.names,
            (std::vector<std::string>{
                "frame",    "t_s",        "x_px",          "y_px",           "u_px",
                "v_px",     "x_mm",       "y_mm",          "u_mm_s",         "v_mm_s",
                "snr",      "peak",       "flag",          "u_sigma_px",     "v_sigma_px",
                "speed_px", "speed_mm_s", "vorticity_1_s", "divergence_1_s", "shear_strain_1_s"}));
  ASSERT_EQ(csv.rows.size(), 165u);
  EXPECT_DOUBLE_EQ(csv.rows[0][csv.col("x_mm")], 15.5 * 0.2);
  EXPECT_DOUBLE_EQ(csv.rows[0][csv.col("t_s")], 0.5 / 100);  // middle of frames 0 and 1
  EXPECT_GT(std::filesystem::file_size(d / "f.png"), 10000u);
}

TEST(PivCli, VideoWithStrideGapAndAverage) {
  TempDir d;
  const auto clip = d / "clip.avi";
  const auto made =
      run_command(gd::test::tool("synthclip").string() +
                  " --field uniform --shift 1.5,0.5 --size 256,256 --frames 12 -q -o " + q(clip));
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto r =
      run_command(piv() + " " + q(clip) + " --stride 2 --average 2 --scale 0.5 --fps 50 -q -o " +
                  q(d / "out.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h5(d / "out.h5");
  // Taken frames 0, 2, ..., 10 give 5 pairs of 2 frames; averaged in twos: 2 fields (the fifth
  // pair has no partner and is dropped).
  EXPECT_EQ(h5.read<long>("frame_a"), (std::vector<long>{0, 4}));
  EXPECT_EQ(h5.read<long>("frame_b"), (std::vector<long>{4, 8}));
  EXPECT_DOUBLE_EQ(h5.number_attribute("/", "frame_separation"), 2.0);
  const auto t = h5.read<double>("t");
  EXPECT_DOUBLE_EQ(t[1], 6.0 / 50);
  const auto u = h5.read<double>("u"), v = h5.read<double>("v"), umm = h5.read<double>("u_mm_s");
  const auto flag = h5.read<int>("flag");
  std::vector<double> uu, vv, mm;
  for (std::size_t k = 0; k < u.size(); ++k)
    if (flag[k] == 0) uu.push_back(u[k]), vv.push_back(v[k]), mm.push_back(umm[k]);
  // 3 px over 2 frames = 1.5 px/frame; 1.5 px/frame · 0.5 mm/px · 50 /s = 37.5 mm/s.
  EXPECT_NEAR(median(uu), 1.5, 0.02);
  EXPECT_NEAR(median(vv), 0.5, 0.02);
  EXPECT_NEAR(median(mm), 37.5, 0.5);
}

// Lab-files issue item 5: `--each` makes several videos separate experiments, each analysed on
// its own into OUT/<name>/ with its own frame rate; a broken input is named and does not stop the
// others (exit 1); a file name for the folder is refused before any work.
TEST(PivCli, EachAnalysesSeparateExperimentsIntoTheirOwnFolders) {
  TempDir d;
  const std::vector<std::tuple<std::string, double, double>> clips = {{"a", 1.5, 25.0},
                                                                      {"b", -0.75, 50.0}};
  std::string ins;
  for (const auto& [name, shift, fps] : clips) {
    const auto clip = d / (name + ".avi");
    const auto made = run_command(
        gd::test::tool("synthclip").string() + " --field uniform --shift " + format_number(shift) +
        ",0 --size 192,192 --frames 3 --fps " + format_number(fps) + " -q -o " + q(clip));
    ASSERT_EQ(made.exit_code, 0) << made.err;
    ins += q(clip) + " ";
  }
  std::ofstream(d / "c.avi") << "not a video\n";
  const auto r = run_command(piv() + " " + ins + q(d / "c.avi") + " --each --scale 0.5 -q -o " +
                             q(d / "out") + " --plot speed.png");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("c.avi"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 of 3 inputs failed"), std::string::npos) << r.err;
  for (const auto& [name, shift, fps] : clips) {
    const auto dir = d / "out" / name;
    ASSERT_TRUE(std::filesystem::exists(dir / "field.h5")) << dir;
    EXPECT_TRUE(std::filesystem::exists(dir / "speed.png")) << dir;
    H5Reader h5(dir / "field.h5");
    std::vector<double> mm;
    const auto umm = h5.read<double>("u_mm_s");
    const auto flag = h5.read<int>("flag");
    for (std::size_t k = 0; k < umm.size(); ++k)
      if (flag[k] == 0) mm.push_back(umm[k]);
    // Its own shift at its own frame rate: px/frame · 0.5 mm/px · fps.
    EXPECT_NEAR(median(mm), shift * 0.5 * fps, 0.02 * std::abs(shift * 0.5 * fps)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(d / "out" / "c"));
  EXPECT_FALSE(gd::test::has_partials(d.path()));
  const auto file = run_command(piv() + " " + ins + " --each --scale 0.5 -q -o " + q(d / "f.h5"));
  EXPECT_EQ(file.exit_code, 2) << file.err;
  EXPECT_NE(file.err.find("not a .h5 file"), std::string::npos) << file.err;
  EXPECT_FALSE(std::filesystem::exists(d / "f.h5"));
}

// Issue 9, defect 9: a printf sequence with a missing file (frame 2 of 0..4) pairs frames 1
// and 3; their displacement is two frames' worth, so the speed must not double there.
TEST(PivCli, GappedSequenceReportsTheTrueSpeed) {
  TempDir d;
  const auto made = run_command(gd::test::tool("synthclip").string() +
                                " --field uniform --shift 2,1 --size 256,192 --frames 5 -q -o " +
                                q(d / "seq") + "/");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  ASSERT_TRUE(std::filesystem::remove(d / "seq" / "frame_00002.png"));
  const auto r = run_command(piv() + " " + q(d / "seq" / "frame_%05d.png") +
                             " --scale 0.5 --fps 50 -q -o " + q(d / "out.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h5(d / "out.h5");
  EXPECT_EQ(h5.read<long>("frame_a"), (std::vector<long>{0, 1, 3}));
  EXPECT_EQ(h5.read<long>("frame_b"), (std::vector<long>{1, 3, 4}));
  const auto t = h5.read<double>("t");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[1], 2.0 / 50);  // midway between frames 1 and 3
  const auto u = h5.read<double>("u"), v = h5.read<double>("v"), umm = h5.read<double>("u_mm_s");
  const auto flag = h5.read<int>("flag");
  const std::size_t per = u.size() / 3;
  for (std::size_t field = 0; field < 3; ++field) {
    std::vector<double> uu, vv, mm;
    for (std::size_t k = field * per; k < (field + 1) * per; ++k)
      if (flag[k] == 0) uu.push_back(u[k]), vv.push_back(v[k]), mm.push_back(umm[k]);
    ASSERT_FALSE(uu.empty());
    EXPECT_NEAR(median(uu), 2.0, 0.03) << "field " << field;
    EXPECT_NEAR(median(vv), 1.0, 0.03) << "field " << field;
    EXPECT_NEAR(median(mm), 50.0, 1.0) << "field " << field;  // 2 px/frame · 0.5 mm · 50 /s
  }
}

TEST(PivCli, RoiPolygonMaskAndOverlayVideo) {
  TempDir d;
  write_pair(d, {1.0, 2.0});
  const auto r =
      run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") +
                  " --roi 32,16,192,160 --mask-polygon '30,14;130,14;130,100;30,100' -q -o " +
                  q(d / "f.h5") + " --overlay " + q(d / "o.avi"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  H5Reader h5(d / "f.h5");
  const auto x = h5.read<double>("x"), y = h5.read<double>("y");
  ASSERT_EQ(x.size(), 11u);  // (192 − 32) / 16 + 1
  ASSERT_EQ(y.size(), 9u);   // (160 − 32) / 16 + 1
  EXPECT_DOUBLE_EQ(x[0], 32 + 15.5);
  EXPECT_DOUBLE_EQ(y[0], 16 + 15.5);
  const auto flag = h5.read<int>("flag");
  const auto u = h5.read<double>("u");
  int masked = 0;
  for (std::size_t k = 0; k < flag.size(); ++k) {
    // MATPIV's rule: masked when the window's centre pixel (x0 + 16, y0 + 16) is inside.
    const double cx = x[k % x.size()] + 0.5, cy = y[k / x.size()] + 0.5;
    const bool inside = cx > 30 && cx < 130 && cy > 14 && cy < 100;
    EXPECT_EQ(flag[k] == 2, inside) << cx << "," << cy;
    masked += flag[k] == 2;
    if (flag[k] == 2) {
      EXPECT_TRUE(std::isnan(u[k]));
    }
  }
  EXPECT_GT(masked, 10);
  auto video = open_frames((d / "o.avi").string());
  EXPECT_EQ(video->frame_size(), cv::Size(256, 192));
  EXPECT_TRUE(video->next().has_value());
  // As .mp4 the overlay is H.264, which a browser plays.
  ASSERT_EQ(run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") + " -q --overlay " +
                        q(d / "o.mp4"))
                .exit_code,
            0);
  const auto probe = run_command(
      "ffprobe -v error -select_streams v:0 -show_entries stream=codec_name -of csv=p=0 " +
      q(d / "o.mp4"));
  EXPECT_EQ(probe.out, "h264\n") << probe.err;
}

TEST(PivCli, ThreadCountGivesIdenticalFiles) {
  TempDir d;
  write_pair(d, {3.3, 1.7});
  for (int th : {1, 2}) {
    std::string name = "t";
    name += std::to_string(th);
    name += ".csv";
    const auto r =
        run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") + " --deform -q -o " +
                    q(d / name) + " --threads " + std::to_string(th));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto body = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::string line, all;
    while (std::getline(in, line))
      if (line.rfind("#", 0) != 0) all += line + "\n";
    return all;
  };
  EXPECT_EQ(body(d / "t1.csv"), body(d / "t2.csv"));
}

TEST(PivCli, BlankFramesGiveFailedVectorsAndNoNaNInValidOnes) {
  TempDir d;
  for (int level : {0, 128}) {
    const cv::Mat flat(160, 160, CV_8U, cv::Scalar(level));
    cv::imwrite((d / "a.png").string(), flat);
    cv::imwrite((d / "b.png").string(), flat);
    const auto r = run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") + " -q -o " +
                               q(d / "f.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Table t = read_csv((d / "f.csv").string());
    ASSERT_FALSE(t.rows.empty());
    for (const auto& row : t.rows) {
      EXPECT_EQ(row[t.col("flag")], 3.0);
      EXPECT_TRUE(std::isnan(row[t.col("u_px")]));
    }
  }
  // Half textured, half black: the black side is no signal (flag 4, not filled from the
  // textured side) by default; with --no-signal 0 it fails or is interpolated. Never a NaN that
  // claims to be a value.
  const Pair p = make_pair_images(default_particles({256, 160}, 8),
                                  [](cv::Point2d) { return cv::Point2d(1.5, 0.5); });
  cv::Mat a = p.a.clone(), b = p.b.clone();
  a(cv::Rect(128, 0, 128, 160)).setTo(0);
  b(cv::Rect(128, 0, 128, 160)).setTo(0);
  cv::imwrite((d / "a.png").string(), a);
  cv::imwrite((d / "b.png").string(), b);
  for (const char* extra : {"", " --no-replace", " --no-signal 0", " --no-signal 0 --no-replace"}) {
    const auto r = run_command(piv() + " " + q(d / "a.png") + " " + q(d / "b.png") + extra +
                               " -q -o " + q(d / "h.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Table t = read_csv((d / "h.csv").string());
    int failed = 0, valid = 0, blank = 0;
    for (const auto& row : t.rows) {
      const int fl = static_cast<int>(row[t.col("flag")]);
      const bool finite = std::isfinite(row[t.col("u_px")]) && std::isfinite(row[t.col("v_px")]);
      EXPECT_EQ(finite, fl == 0 || fl == 1) << extra;
      failed += fl == 3;
      valid += fl == 0;
      blank += fl == 4;
      // The black side starts at x = 128: a window centred beyond 128 + 16 holds no particle.
      const bool off = std::string(extra).find("--no-signal 0") != std::string::npos;
      if (!off && row[t.col("x_px")] >= 128 + 16) {
        EXPECT_EQ(fl, 4) << extra << " x " << row[t.col("x_px")];
      }
    }
    EXPECT_GT(valid, 0) << extra;
    if (std::string(extra).find("--no-signal 0") != std::string::npos) {
      EXPECT_EQ(blank, 0) << extra;
      if (std::string(extra).find("--no-replace") != std::string::npos) {
        EXPECT_GT(failed, 0) << extra;
      }
    }
  }
}

struct BadCase {
  std::string args;
  int exit_code;
  std::string message;
};

TEST(PivCli, BadInputFailsClearlyAndWritesNothing) {
  TempDir d;
  write_pair(d, {1, 1}, {256, 192});
  const Pair other =
      make_pair_images(default_particles({200, 192}, 9), [](cv::Point2d) { return cv::Point2d(); });
  cv::imwrite((d / "narrow.png").string(), other.a);
  cv::imwrite((d / "mask_small.png").string(), cv::Mat(100, 100, CV_8U, cv::Scalar(0)));
  const std::string ab = q(d / "a.png") + " " + q(d / "b.png");
  const std::string out = " -o " + q(d / "out.h5") + " --csv " + q(d / "out.csv");
  const std::vector<BadCase> cases{
      {q(d / "a.png") + " " + q(d / "narrow.png") + out, 1, "differs from the first frame"},
      {ab + " --windows 512" + out, 1, "larger than"},
      {ab + " --windows 64,16,4" + out, 2, "at least 8"},
      {ab + " --windows 64,x" + out, 2, "--windows"},
      {ab + " --overlap 1" + out, 2, "--overlap"},
      {ab + " --overlap 1.5" + out, 2, "--overlap"},
      {ab + " --mask " + q(d / "mask_small.png") + out, 1, "mask_small.png: mask is 100x100"},
      {ab + " --mask " + q(d / "missing.png") + out, 1, "missing.png"},
      {ab + " --roi 0,0,300,100" + out, 1, "--roi"},
      {ab + " -o " + q(d / "out.txt"), 1, "unknown output format"},
      {ab, 1, "no output"},
      {q(d / "a.png") + out, 1, "not enough frames"},
      {q(d / "nothing.png") + " " + q(d / "b.png") + out, 1, "nothing.png"},
      {ab + " --gap 0" + out, 2, "--gap"},
      {ab + " --threads 0" + out, 2, "--threads"},
      {ab + " --average 3" + out, 1, "fewer than --average"},
      {ab + " --plot " + q(d / "p.png") + " --speed-max -1", 1, "--speed-max: must be"},
      // A failure after the HDF5, its XDMF sidecar and the MAT-file were written: none lands.
      {ab + out + " -o " + q(d / "out.mat") + " --plot " + q(d / "p.png") + " --plot-field 3", 1,
       "--plot-field"},
      {ab + out + " -o " + q(d / "out.mat") + " --clahe 4", 1, "--clahe"},
      {ab + out + " --highpass -1", 1, "--highpass"},
      {ab + " --average all --csv " + q(d / "out.csv"), 1, "--average"},
  };
  const auto before = list_files(d.path());
  for (const auto& c : cases) {
    const auto r = run_command(piv() + " " + c.args);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("piv: error: "), std::string::npos) << r.err;
    EXPECT_EQ(list_files(d.path()), before) << c.args;
  }
}

TEST(PivCli, HelpAndVersion) {
  const auto h = run_command(piv() + " --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("piv A.png B.png -o field.h5"), std::string::npos);
  EXPECT_NE(h.out.find("--deform"), std::string::npos);
  const auto v = run_command(piv() + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("granudrop"), std::string::npos);
}

}  // namespace
}  // namespace gd::piv::test
