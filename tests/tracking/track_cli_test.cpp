// The `track` CLI as a user runs it: the output folder's files and their content, several
// repetitions, bad input with its messages and exit codes, and streaming memory.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "data_samples/synthetic_droplet.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::samples::DropletClipParams;
using gd::samples::SyntheticDropletClip;

std::string track_cmd(const std::string& args) {
  return gd::test::tool("track").string() + " -q " + args;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Column names of a granudrop CSV (after the # lines).
std::vector<std::string> csv_columns(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  while (std::getline(f, line) && line.rfind("#", 0) == 0) {
  }
  std::vector<std::string> cols;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cols.push_back(c);
  return cols;
}

TEST(TrackCli, WritesTheOutputFolder) {
  gd::test::TempDir tmp;
  DropletClipParams p;
  p.frames = 130;
  const SyntheticDropletClip clip(p);
  gd::samples::write_clip(clip, (tmp / "clip.avi").string());
  const fs::path out = tmp / "out";
  // No --fps: the video carries 50 Hz.
  const auto r = gd::test::run_command(track_cmd((tmp / "clip.avi").string() + " --scale 0.39 -o " +
                                                 out.string() + " --overlay --mask-stride 10"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("alpha_asym = "), std::string::npos) << r.out;
  for (const char* f :
       {"edges.csv", "summary.json", "alpha.png", "trajectories.png", "masks.h5", "overlay.avi"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The six results and the marker that makes the folder replaceable by the next track run.
  EXPECT_TRUE(gd::test::list_files(out).size() == 7u) << "nothing partial left";
  EXPECT_TRUE(fs::exists(out / ".granudrop-output"));
  EXPECT_FALSE(gd::test::has_partials(tmp.path()));
  // The overlay is in colour (outline, edges and origin told apart by colour), not grey.
  const auto probe = gd::test::run_command(
      "ffprobe -v error -select_streams v:0 -show_entries stream=pix_fmt -of csv=p=0 " +
      (out / "overlay.avi").string());
  EXPECT_EQ(probe.exit_code, 0) << probe.err;
  EXPECT_EQ(probe.out.find("gray"), std::string::npos) << probe.out;

  const auto cols = csv_columns(out / "edges.csv");
  for (const char* c :
       {"frame", "t_s", "left_x_px", "left_y_px", "right_x_px", "right_y_px", "left_x_mm",
        "left_y_mm", "right_x_mm", "right_y_mm", "y_h_mm", "alpha_deg", "n_fragments"})
    EXPECT_NE(std::find(cols.begin(), cols.end(), c), cols.end()) << c;
  const std::string csv = read_text(out / "edges.csv");
  EXPECT_NE(csv.find("# calibration: mm_per_px=0.390000 fps=50.000000"), std::string::npos);

  const auto j = gd::read_json(out / "summary.json");
  for (const char* k : {"alpha_asym_deg", "alpha_asym_se_deg", "k1_deg", "k2_per_mm", "r2",
                        "v_vert_mm_s", "v_hor_mm_s", "alpha_velocity_deg", "splits", "fit_range_mm",
                        "calibration", "settings", "provenance"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_NEAR(j["alpha_asym_deg"].get<double>(), p.alpha_asym_deg, 1.0);
  EXPECT_NEAR(j["k2_per_mm"].get<double>(), p.k2_per_mm, 0.1 * p.k2_per_mm);
  EXPECT_GT(j["alpha_asym_se_deg"].get<double>(), 0.0);
  ASSERT_EQ(j["splits"].size(), 1u);
  EXPECT_NEAR(j["splits"][0]["time_s"].get<double>(), p.split_frame / p.fps, 2.0 / p.fps);
  EXPECT_EQ(j["splits"][0]["parent"], 0);
  EXPECT_EQ(j["splits"][0]["children"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["calibration"]["fps"].get<double>(), 50.0);
  EXPECT_EQ(j["repetitions"][0]["white_threshold"]["method"], "otsu");
  EXPECT_GT(j["repetitions"][0]["white_threshold"]["value"].get<double>(), 0.0);
  EXPECT_NE(j["provenance"]["command_line"].get<std::string>().find("--scale 0.39"),
            std::string::npos);

  gd::H5Reader h5(out / "masks.h5");
  const auto dims = h5.dims("repetition0/masks");
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_EQ(dims[0], 13u);  // every 10th of 130 frames
  EXPECT_EQ(dims[1], static_cast<unsigned long long>(p.size.height / 2));
  EXPECT_EQ(dims[2], static_cast<unsigned long long>(p.size.width / 2));
  const auto frames = h5.read<std::int64_t>("repetition0/frame");
  EXPECT_EQ(frames[1], 10);
  const auto m = h5.read<std::uint8_t>("repetition0/masks");
  long on = 0;
  for (auto v : m) on += v;
  EXPECT_GT(on, 0);
  EXPECT_NE(h5.string_attribute("/", gd::kAttrTool), "");
}

TEST(TrackCli, RepetitionsAreAveragedOnACommonGrid) {
  gd::test::TempDir tmp;
  std::string inputs;
  for (int i = 0; i < 3; ++i) {
    DropletClipParams p;
    p.frames = 110;
    p.seed = 20 + static_cast<std::uint64_t>(i);
    p.alpha_asym_deg = 58.0 + 2.0 * i;  // repetitions scatter: 58, 60, 62
    const std::string f = (tmp / ("run" + std::to_string(i) + ".avi")).string();
    gd::samples::write_clip(SyntheticDropletClip(p), f);
    inputs += f + " ";
  }
  const fs::path out = tmp / "out";
  const auto r =
      gd::test::run_command(track_cmd(inputs + "--scale 0.39 --fps 50 -o " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = gd::read_json(out / "summary.json");
  EXPECT_EQ(j["n_repetitions"], 3);
  ASSERT_EQ(j["repetitions"].size(), 3u);
  EXPECT_EQ(j["fit_of"], "mean of the repetitions on a common y_h grid");
  EXPECT_NEAR(j["alpha_asym_deg"].get<double>(), 60.0, 1.0);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(j["repetitions"][i]["fit"]["alpha_asym_deg"].get<double>(), 58.0 + 2.0 * i, 1.0);
  EXPECT_EQ(j["splits"].size(), 3u);
  EXPECT_TRUE(j["splits"][2].contains("repetition"));
  // The band: standard deviation of three repetitions 2° apart in α_asym, far along y_h.
  const auto cols = csv_columns(out / "alpha_mean.csv");
  EXPECT_EQ(cols,
            (std::vector<std::string>{"y_h_mm", "alpha_mean_deg", "alpha_std_deg", "repetitions"}));
  std::ifstream f(out / "alpha_mean.csv");
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty() && line[0] != '#') last = line;
  std::stringstream ss(last);
  double y = 0, mean = 0, sd = 0;
  char comma = 0;
  ss >> y >> comma >> mean >> comma >> sd;
  // The repetitions follow α_i(y) = a_i + (180 − a_i)·e^(−k2·y), a_i = 58, 60, 62: their mean is
  // the 60° law and their standard deviation 2·(1 − e^(−k2·y)).
  const double e = std::exp(-0.08 * y);
  EXPECT_GT(y, 40.0);
  EXPECT_NEAR(mean, 60.0 + 120.0 * e, 1.0);
  EXPECT_NEAR(sd, 2.0 * (1.0 - e), 0.7);
  EXPECT_NEAR(j["v_vert_mm_s"].get<double>(), 25.0, 1.0);
  EXPECT_GT(j["v_hor_sd_mm_s"].get<double>(), 0.0);
}

TEST(TrackCli, BadInputGetsAClearMessageAndNoOutput) {
  gd::test::TempDir tmp;
  const fs::path out = tmp / "out";
  auto expect_failure = [&](const std::string& clip, const std::string& extra, int code,
                            const std::string& message) {
    const auto r = gd::test::run_command(
        track_cmd(clip + " --scale 0.39 --fps 50 -o " + out.string() + " " + extra));
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("\n"), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_NE(r.err.find("track: error: "), std::string::npos) << r.err;
    if (code == 1 || code == 2) {
      EXPECT_FALSE(fs::exists(out)) << message;
      EXPECT_FALSE(gd::test::has_partials(tmp.path())) << message;
    }
  };
  {  // No droplet: bulk and tracers only.
    DropletClipParams p;
    p.mode = DropletClipParams::Mode::Empty;
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "empty.avi").string(), 12);
    expect_failure((tmp / "empty.avi").string(), "", 1, "no droplet found");
  }
  {  // The droplet cut by the image's left border.
    DropletClipParams p;
    p.mode = DropletClipParams::Mode::Straight;
    p.origin_px = {8.0, 100.0};
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "border.avi").string(), 12);
    expect_failure((tmp / "border.avi").string(), "", 1, "touches the image border");
  }
  {  // Shorter than the fit needs.
    DropletClipParams p;
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "short.avi").string(), 6);
    expect_failure((tmp / "short.avi").string(), "", 1, "needs at least 10");
  }
  {  // Usage: no scale, a bad threshold.
    DropletClipParams p;
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "ok.avi").string(), 12);
    const auto r = gd::test::run_command(
        track_cmd((tmp / "ok.avi").string() + " --fps 50 -o " + out.string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("--scale"), std::string::npos) << r.err;
    expect_failure((tmp / "ok.avi").string(), "--white-threshold bright", 1, "--white-threshold");
    expect_failure((tmp / "missing.avi").string(), "", 1, "missing.avi: no such file");
  }
  {  // The split is there but the clip stops before α levels off: no α_asym, exit 3, and
     // everything else is written.
    DropletClipParams p;
    p.frames = 80;  // y_h up to 40 mm = 3.2 decay lengths
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "early.avi").string());
    expect_failure((tmp / "early.avi").string(), "--fit-min-decays 4", 3, "asymptote not reached");
    ASSERT_TRUE(fs::exists(out / "summary.json"));
    const auto j = gd::read_json(out / "summary.json");
    EXPECT_TRUE(j["alpha_asym_deg"].is_null());
    EXPECT_TRUE(j["k2_per_mm"].is_null());
    EXPECT_FALSE(j["fit_converged"].get<bool>());
    EXPECT_NE(j["fit_status"].get<std::string>().find("asymptote not reached"), std::string::npos);
    EXPECT_EQ(j["splits"].size(), 1u);
    EXPECT_TRUE(fs::exists(out / "edges.csv"));
    EXPECT_TRUE(fs::exists(out / "alpha.png"));
  }
}

TEST(TrackCli, NoSplitIsAResultAndTheOriginCanBeTheCentre) {
  gd::test::TempDir tmp;
  DropletClipParams p;
  p.mode = DropletClipParams::Mode::Straight;
  gd::samples::write_clip(SyntheticDropletClip(p), (tmp / "small.avi").string(), 20);
  const fs::path out = tmp / "out";
  const auto r = gd::test::run_command(
      track_cmd((tmp / "small.avi").string() + " --scale 0.39 --origin centre -o " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no split detected"), std::string::npos) << r.out;
  const auto j = gd::read_json(out / "summary.json");
  EXPECT_TRUE(j["no_split"].get<bool>());
  EXPECT_TRUE(j["alpha_asym_deg"].is_null());
  EXPECT_TRUE(j["splits"].empty());
  EXPECT_EQ(j["settings"]["origin"], "centre");
  const auto& run = j["repetitions"][0];
  EXPECT_EQ(run["origin_px"], run["initial_centroid_px"]);
  // Seen from the droplet's centre the initial edges subtend less than 180°.
  std::ifstream f(out / "edges.csv");
  std::string line;
  while (std::getline(f, line) && line[0] == '#') {
  }
  std::getline(f, line);  // frame 0
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
  const auto cols = csv_columns(out / "edges.csv");
  const auto k =
      static_cast<std::size_t>(std::find(cols.begin(), cols.end(), "alpha_deg") - cols.begin());
  ASSERT_LT(k, v.size());
  EXPECT_LT(std::stod(v[k]), 170.0);
  EXPECT_GT(std::stod(v[k]), 0.0);
}

TEST(TrackCli, MemoryDoesNotGrowWithTheVideosLength) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer quarantines freed memory, so peak RSS grows with the number "
                  "of allocations: measured in the optimised build only";
#endif
  gd::test::TempDir tmp;
  DropletClipParams p;
  p.mode = DropletClipParams::Mode::Straight;
  p.size = {320, 256};
  p.origin_px = {160.0, 60.0};
  p.y_h_mm_per_frame = 0.1;
  p.frames = 300;
  const SyntheticDropletClip clip(p);
  auto peak = [&](int frames) {
    const std::string n = std::to_string(frames);
    const std::string f = (tmp / ("c" + n)).string() + ".avi";
    gd::samples::write_clip(clip, f, frames);
    const fs::path out = tmp / ("o" + n);
    const auto r = gd::test::run_command(track_cmd(f + " --scale 0.39 -o " + out.string()));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return gd::read_json(out / "summary.json")["resources"]["peak_rss_mb"].get<double>();
  };
  const double short_mb = peak(60), long_mb = peak(300);
  // Keeping the 240 extra frames (80 kB each as 8-bit, 320 kB as float) would add 19-77 MB.
  std::cout << "peak RSS: 60 frames " << short_mb << " MB, 300 frames " << long_mb << " MB\n";
  EXPECT_LT(long_mb - short_mb, 5.0);
}

// Lab-files issue item 5: `--each` makes several inputs separate experiments, each tracked on
// its own into OUT/<name>/; a broken input is named and does not stop the others (exit 1), and
// two inputs that would share a folder are refused before any work.
TEST(TrackCli, EachTracksSeparateExperimentsIntoTheirOwnFolders) {
  gd::test::TempDir tmp;
  fs::create_directories(tmp / "day1");
  fs::create_directories(tmp / "day2");
  std::vector<double> angles;
  for (const auto& [name, alpha, seed] :
       {std::tuple{"day1/a.avi", 50.0, 11u}, std::tuple{"day2/b.avi", 70.0, 12u}}) {
    DropletClipParams p;
    p.frames = 130;
    p.alpha_asym_deg = alpha;
    p.seed = seed;
    gd::samples::write_clip(SyntheticDropletClip(p), (tmp / name).string());
    angles.push_back(alpha);
  }
  std::ofstream(tmp / "c.avi") << "not a video\n";
  const fs::path out = tmp / "out";
  const std::string ins = (tmp / "day1/a.avi").string() + " " + (tmp / "day2/b.avi").string() +
                          " " + (tmp / "c.avi").string();
  const auto r = gd::test::run_command(track_cmd(ins + " --each --scale 0.39 -o " + out.string()));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("c.avi"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 of 3 inputs failed"), std::string::npos) << r.err;
  // Each experiment fitted on its own: its own angle, not their average.
  for (std::size_t k = 0; k < 2; ++k) {
    const fs::path folder = out / (k == 0 ? "a" : "b");
    ASSERT_TRUE(fs::exists(folder / "summary.json")) << folder;
    const auto j = gd::read_json(folder / "summary.json");
    EXPECT_NEAR(j["alpha_asym_deg"].get<double>(), angles[k], 6.0) << folder;
  }
  EXPECT_FALSE(fs::exists(out / "c"));
  EXPECT_FALSE(gd::test::has_partials(tmp.path()));
  EXPECT_NE(r.out.find((tmp / "day1/a.avi").string() + ": alpha_asym = "), std::string::npos)
      << r.out;
  // The same name twice: refused up front, naming both.
  fs::copy_file(tmp / "day2/b.avi", tmp / "day1/b.avi");
  const auto clash = gd::test::run_command(
      track_cmd((tmp / "day1/b.avi").string() + " " + (tmp / "day2/b.avi").string() +
                " --each --scale 0.39 -o " + (tmp / "out2").string()));
  EXPECT_EQ(clash.exit_code, 2) << clash.err;
  EXPECT_NE(clash.err.find("day1/b.avi"), std::string::npos) << clash.err;
  EXPECT_NE(clash.err.find("day2/b.avi"), std::string::npos) << clash.err;
  EXPECT_FALSE(fs::exists(tmp / "out2"));
}

}  // namespace
