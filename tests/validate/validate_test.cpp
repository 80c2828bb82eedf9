// `validate` on analysed synthetic droplet cases (data_samples): a case against itself agrees on
// every metric; copies with one known change disagree on exactly the matching metric, by the
// known amount; another calibration gives the same verdicts; bad input is a one-line error with
// nothing left under the report's name; the report opens in a headless browser.
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <regex>

#include <unistd.h>

#include "core/error.hpp"
#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"
#include "tests/validate/case_factory.hpp"
#include "tracking/track_job.hpp"
#include "tracking/track_names.hpp"
#include "validate/null_spread.hpp"
#include "validate/paper_facts.hpp"
#include "validate/tolerances.hpp"
#include "validate/validate_job.hpp"

namespace {

namespace fs = std::filesystem;
using namespace gd::validate;
using nlohmann::json;

// One analysed case shared by the tests: a split at frame 44, a second-generation split of each
// daughter from frame 80 (apart at 95), 130 frames at 50 Hz.
class ValidateCases : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new gd::test::TempDir();
    gd::samples::DropletClipParams p;
    p.frames = 130;
    p.second_split_start = 80;
    p.second_split_frame = 95;
    // CTest runs every test in its own process: the case is made once per build of this
    // binary (its modification time names the cache), atomically, and then only read.
    const fs::path exe = fs::read_symlink("/proc/self/exe");
    const auto stamp = fs::last_write_time(exe).time_since_epoch().count();
    make_case_ = exe.parent_path() / "test_validate_cache" / ("base-" + std::to_string(stamp));
    if (!fs::exists(make_case_ / "track" / "summary.json")) {
      const fs::path work = tmp_->path() / "base";
      gd::validate::test::make_case(work, p);
      fs::create_directories(make_case_.parent_path());
      const fs::path staged = make_case_.string() + ".tmp" + std::to_string(::getpid());
      fs::copy(work, staged, fs::copy_options::recursive);
      std::error_code ec;
      fs::rename(staged, make_case_, ec);  // fails when another process got there first
      if (ec) fs::remove_all(staged);
      // Cases of earlier builds are stale.
      for (const auto& e : fs::directory_iterator(make_case_.parent_path()))
        if (e.path() != make_case_ &&
            e.path().filename().string().find(".tmp") == std::string::npos)
          fs::remove_all(e.path(), ec);
    }
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static fs::path base() { return make_case_; }
  // A fresh copy of the base case.
  fs::path copy(const std::string& name) {
    const fs::path to = dir_.path() / name;
    gd::validate::test::copy_case(base(), to);
    return to;
  }
  // These tests check each metric against a change of known size, at the fixed tolerances;
  // the null's own tests (NullSpread) judge against the spread of repetitions.
  static ValidateJob fixed_tolerances() {
    ValidateJob job;
    job.tolerances.null_factor = 0.0;
    return job;
  }
  ValidateResult validate(const fs::path& sim, const fs::path& exp, const std::string& report,
                          ValidateJob job = fixed_tolerances()) {
    job.simulation.inputs = {sim.string()};
    job.experiment.inputs = {exp.string()};
    job.output = (dir_.path() / report).string();
    job.quiet = true;
    gd::Provenance p;
    p.tool = "validate";
    p.version = "test";
    p.command_line = "validate (test)";
    return run_validate_job(job, p);
  }
  static std::map<std::string, Metric> by_id(const ValidateResult& r) {
    std::map<std::string, Metric> m;
    for (const auto& x : r.metrics) m[x.id] = x;
    return m;
  }
  // Every metric agrees except `which`, which disagrees.
  static void expect_only(const ValidateResult& r, const std::string& which) {
    for (const auto& m : r.metrics) {
      if (m.id == which)
        EXPECT_EQ(m.verdict, Verdict::Disagree) << m.id << " " << m.value << " " << m.reason;
      else
        EXPECT_EQ(m.verdict, Verdict::Agree)
            << m.id << " " << m.value << " tol " << m.tolerance << " " << m.reason;
    }
  }
  gd::test::TempDir dir_;
  static gd::test::TempDir* tmp_;
  static fs::path make_case_;
};
gd::test::TempDir* ValidateCases::tmp_ = nullptr;
fs::path ValidateCases::make_case_;

const std::vector<std::string> kAllMetrics = {
    "mask_iou", "trajectory_rms", "alpha_rms", "alpha_asym",     "split_count", "split_times",
    "v_vert",   "v_hor",          "piv_rms",   "vortex_centres", "circle_speed"};

TEST_F(ValidateCases, ACaseAgainstItselfAgreesOnEveryMetric) {
  const auto r = validate(base(), base(), "self");
  std::vector<std::string> ids;
  for (const auto& m : r.metrics) ids.push_back(m.id);
  EXPECT_EQ(ids, kAllMetrics);
  for (const auto& m : r.metrics) {
    EXPECT_EQ(m.verdict, Verdict::Agree) << m.id << ": " << m.reason;
    if (m.id == "mask_iou") {
      EXPECT_DOUBLE_EQ(m.value, 1.0);
    } else if (m.id != "piv_rms") {
      EXPECT_NEAR(m.value, 0.0, 1e-12) << m.id;
    }
  }
  const auto m = by_id(r);
  EXPECT_GE(m.at("mask_iou").detail["matched_times"].get<int>(), 20);
  EXPECT_DOUBLE_EQ(m.at("split_count").simulation, 3.0);  // the first split and two more
  // The fit stops at the second split (y_h ≈ 40 mm): the tracker gives 62.7° for the 60° law.
  EXPECT_NEAR(m.at("alpha_asym").simulation, 60.0, 4.0);
  for (const char* f : {"index.html", "metrics.json", "plots/trajectories.png",
                        "plots/trajectories.svg", "plots/alpha.png", "plots/alpha.svg",
                        "plots/piv_simulation.png", "plots/piv_experiment.svg"})
    EXPECT_TRUE(fs::exists(dir_.path() / "self" / f)) << f;
  EXPECT_FALSE(gd::test::has_partials(dir_.path()));
}

TEST_F(ValidateCases, AShiftedTrajectoryDisagreesOnTheTrajectoryOnlyByTheShift) {
  for (double d : {2.5, 4.0, 7.0}) {
    const fs::path b = copy("shift" + std::to_string(d));
    gd::validate::test::shift_edges(b / "track", 0.6 * d, 0.8 * d);  // |shift| = d
    const auto r = validate(b, base(), "r_shift" + std::to_string(d));
    expect_only(r, "trajectory_rms");
    EXPECT_NEAR(by_id(r).at("trajectory_rms").value, d, 1e-6);
  }
}

TEST_F(ValidateCases, ADifferentAlphaAsymDisagreesOnAlphaAsymOnly) {
  for (double d : {3.0, -6.0}) {
    const fs::path b = copy("asym" + std::to_string(d));
    gd::validate::test::edit_summary(b / "track", [&](json& j) {
      j["alpha_asym_deg"] = j["alpha_asym_deg"].get<double>() + d;
      j["fit"]["alpha_asym_deg"] = j["fit"]["alpha_asym_deg"].get<double>() + d;
    });
    const auto r = validate(b, base(), "r_asym" + std::to_string(d));
    expect_only(r, "alpha_asym");
    const auto m = by_id(r).at("alpha_asym");
    EXPECT_NEAR(m.value, std::abs(d), 1e-9);
    EXPECT_NEAR(m.simulation - m.experiment, d, 1e-9);
  }
}

TEST_F(ValidateCases, OneSplitFewerDisagreesOnTheSplitCountOnly) {
  const fs::path b = copy("fewer");
  gd::validate::test::edit_summary(b / "track", [](json& j) {
    j["splits"].erase(j["splits"].size() - 1);
    auto& s = j["repetitions"][0]["splits"];
    s.erase(s.size() - 1);
  });
  const auto r = validate(b, base(), "r_fewer");
  expect_only(r, "split_count");
  const auto m = by_id(r).at("split_count");
  EXPECT_DOUBLE_EQ(m.value, 1.0);
  EXPECT_DOUBLE_EQ(m.simulation, 2.0);
}

TEST_F(ValidateCases, RepetitionsAreAveragedWithBands) {
  // Three repetitions whose edges lie 1.5 mm above, on and below the base's: their mean is the
  // base, so every metric agrees with it, and the band is the spread.
  ValidateJob job;
  for (double d : {-1.5, 0.0, 1.5}) {
    const fs::path c = copy("rep" + std::to_string(d));
    gd::validate::test::shift_edges(c / "track", 0.0, d);
    job.simulation.inputs.push_back(c.string());
  }
  job.experiment.inputs = {base().string()};
  job.output = (dir_.path() / "r_reps").string();
  job.quiet = true;
  const auto r = run_validate_job(job, gd::Provenance{});
  for (const auto& m : r.metrics) EXPECT_EQ(m.verdict, Verdict::Agree) << m.id << " " << m.value;
  const auto m = by_id(r);
  EXPECT_NEAR(m.at("trajectory_rms").value, 0.0, 1e-6);
  // Three folders: the side's α_asym is a fit of its mean curve, close to the tracker's own.
  EXPECT_NEAR(m.at("alpha_asym").simulation, m.at("alpha_asym").experiment, 0.5);
  EXPECT_EQ(r.document["sides"]["simulation"].size(), 3u);
  const auto doc = gd::read_json(dir_.path() / "r_reps" / "metrics.json");
  EXPECT_EQ(doc["sides"]["simulation"][2]["label"], "simulation 3");
}

// Draws of one scenario as repetitions: copies of the base whose edges lie offset by a random
// amount per repetition (sd 1 mm in x and y), like repetitions of one bed. Two sides of three
// draws each agree on every metric against the spread of their own repetitions, at three fresh
// seeds nobody tuned on; the same sides with the experiment's repetitions 10 mm lower disagree
// on the trajectories (at the first seed). (The tolerance: Student's t for 4 dof at 1 − 0.05/m for
// the m ≈ 10 metrics, 5.6, × ≈ 2 mm × 0.58 ≈ 6.5 mm, with the draws' noise.)
TEST_F(ValidateCases, DrawsOfOneScenarioAgreeAgainstTheirOwnSpreadAndAShiftDoesNot) {
  for (std::uint32_t seed : {4101u, 4102u, 4103u}) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> offset(0.0, 1.0);
    ValidateJob job;
    std::vector<fs::path> cases;
    for (int i = 0; i < 6; ++i) {
      cases.push_back(copy("draw" + std::to_string(seed) + "_" + std::to_string(i)));
      const double dx = offset(rng), dy = offset(rng);
      gd::validate::test::shift_edges(cases.back() / "track", dx, dy);
      (i < 3 ? job.simulation : job.experiment).inputs.push_back(cases.back().string());
    }
    // The shifted sides at the first seed only: each validate here costs seconds (CI's budget).
    for (double drop : seed == 4101u ? std::vector<double>{0.0, 10.0} : std::vector<double>{0.0}) {
      if (drop > 0)  // the experiment's repetitions moved down by `drop` on top of their draws
        for (int i = 3; i < 6; ++i) gd::validate::test::shift_edges(cases[i] / "track", 0, drop);
      job.output = (dir_.path() / ("r_draws" + std::to_string(seed) + "_" +
                                   std::to_string(static_cast<int>(drop))))
                       .string();
      job.quiet = true;
      const auto r = run_validate_job(job, gd::Provenance{});
      const auto m = by_id(r);
      const auto& traj = m.at("trajectory_rms");
      EXPECT_EQ(traj.detail["null"]["source"], "repetitions") << seed;
      EXPECT_EQ(traj.detail["null"]["pairs"], 6) << seed;  // 3 + 3 within the sides
      EXPECT_EQ(traj.detail["null"]["dof"], 4) << seed;    // 2 + 2
      EXPECT_EQ(r.document["null"]["pairs"], 6);
      if (drop == 0.0) {
        for (const auto& x : r.metrics)
          EXPECT_EQ(x.verdict, Verdict::Agree)
              << seed << " " << x.id << " " << x.value << " tol " << x.tolerance << " " << x.test;
      } else {
        EXPECT_EQ(traj.verdict, Verdict::Disagree)
            << seed << " " << traj.value << " tol " << traj.tolerance;
      }
    }
  }
}

// A side given as one track folder of several repetitions: each repetition of a pair of the null
// is its own (its own velocities and α(y_h) fit), not the folder's headline figures, which are
// the same for both and would make every spread 0. Three clips of one law sinking at 0.45, 0.5
// and 0.55 mm per frame (v_vert 22.5 to 27.5 mm/s at 50 fps), tracked as one folder.
TEST_F(ValidateCases, RepetitionsInOneFolderGiveTheirOwnSpread) {
  gd::tracking::TrackJob tj;
  for (int k = 0; k < 3; ++k) {
    gd::samples::DropletClipParams p;
    p.frames = 60;
    p.split_frame = 40;
    p.y_h_mm_per_frame = 0.45 + 0.05 * k;
    p.seed = 51 + k;
    const fs::path clip = dir_.path() / ("rep" + std::to_string(k) + ".avi");
    gd::samples::write_clip(gd::samples::SyntheticDropletClip(p), clip.string());
    tj.inputs.push_back(clip.string());
  }
  tj.output = (dir_.path() / "folder").string();
  tj.calibration.mm_per_px = 0.39;
  tj.track.quiet = true;
  gd::Provenance prov;
  prov.tool = "track";
  (void)gd::tracking::run_track_job(tj, prov);
  ValidateJob job;
  job.simulation.inputs = {tj.output};
  job.experiment.inputs = {base().string()};
  job.output = (dir_.path() / "r_folder").string();
  job.quiet = true;
  const auto r = run_validate_job(job, gd::Provenance{});
  EXPECT_EQ(r.document["null"]["pairs"], 3);
  const auto v = by_id(r).at("v_vert");
  ASSERT_TRUE(v.detail.contains("null")) << v.reason;
  EXPECT_EQ(v.detail["null"]["source"], "repetitions");
  // Pairs 2.5, 2.5 and 5 mm/s apart: RMS 3.5 mm/s, give or take the tracker's own noise.
  EXPECT_NEAR(v.detail["null"]["rms"].get<double>(), 3.5, 1.0) << v.detail.dump();
}

// One repetition per side: the shipped null (measured on seeds of the demo preset) sets the
// tolerance of every metric it lists, and the report says so.
TEST_F(ValidateCases, OneRepetitionPerSideIsJudgedAgainstTheShippedNull) {
  const auto shipped = Tolerances::shipped_null();
  ASSERT_FALSE(shipped.empty()) << "validate/default_tolerances.toml has no [null] table";
  const auto r = validate(base(), base(), "r_default", ValidateJob{});
  for (const auto& m : r.metrics) {
    EXPECT_EQ(m.verdict, Verdict::Agree) << m.id;
    auto it = shipped.find(m.id);
    if (it == shipped.end() || m.verdict == Verdict::NotComparable) continue;
    EXPECT_EQ(m.detail["null"]["source"], "default") << m.id;
    EXPECT_DOUBLE_EQ(m.detail["null"]["rms"].get<double>(), it->second) << m.id;
    EXPECT_DOUBLE_EQ(m.detail["null"]["scale"].get<double>(), 1.0) << m.id;
  }
  std::ifstream html(dir_.path() / "r_default" / "index.html");
  const std::string text((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("the spread is the shipped default"), std::string::npos);
}

TEST_F(ValidateCases, AnotherCalibrationGivesTheSameVerdictsAfterConversion) {
  // Matched: the shifted copy against the base. Mismatched: the same copy at 2× and 3× the
  // resolution (mm per px / 2, / 3), PIV and masks included.
  const fs::path b = copy("shifted");
  gd::validate::test::shift_edges(b / "track", 0.0, 3.0);
  const auto matched = validate(b, base(), "r_matched");
  for (int factor : {2, 3}) {
    const fs::path c = copy("rescaled" + std::to_string(factor));
    gd::validate::test::shift_edges(c / "track", 0.0, 3.0);
    gd::validate::test::rescale(c, factor);
    const auto mism = validate(c, base(), "r_mism" + std::to_string(factor));
    ASSERT_EQ(mism.metrics.size(), matched.metrics.size());
    for (std::size_t i = 0; i < mism.metrics.size(); ++i) {
      const auto& a = matched.metrics[i];
      const auto& m = mism.metrics[i];
      EXPECT_EQ(m.verdict, a.verdict) << m.id;
      // Masks and PIV are resampled at another resolution: equal to a grid cell's rounding.
      const double tol = m.id == "mask_iou" ? 0.02 : m.id.rfind("piv", 0) == 0 ? 0.05 : 1e-6;
      if (std::isfinite(a.value)) {
        EXPECT_NEAR(m.value, a.value, tol * std::max(1.0, std::abs(a.value))) << m.id;
      }
    }
  }
}

TEST_F(ValidateCases, TimeOriginsAndAReTimedCase) {
  // The clip played at half speed: with the footage's clock the split times differ by the
  // factor, and the velocities halve.
  const fs::path b = copy("slow");
  gd::validate::test::retime(b, 2.0);
  const auto r = by_id(validate(b, base(), "r_slow"));
  EXPECT_EQ(r.at("split_times").verdict, Verdict::Disagree);
  EXPECT_NEAR(r.at("split_times").simulation, 2.0 * r.at("split_times").experiment, 1e-9);
  EXPECT_EQ(r.at("v_vert").verdict, Verdict::Disagree);
  EXPECT_NEAR(r.at("v_vert").simulation, 0.5 * r.at("v_vert").experiment, 1e-9);
  EXPECT_EQ(r.at("piv_rms").verdict, Verdict::NotComparable);
  EXPECT_NE(r.at("piv_rms").reason.find("no PIV on the simulation side"), std::string::npos);
  // First motion as the time origin: the base against itself still agrees everywhere.
  ValidateJob job = fixed_tolerances();
  job.align.time = TimeOrigin::Motion;
  const auto m = validate(base(), base(), "r_motion", job);
  for (const auto& x : m.metrics) EXPECT_EQ(x.verdict, Verdict::Agree) << x.id;
}

TEST_F(ValidateCases, PaperFactsOfFig1) {
  // At 50 Hz the synthetic droplet splits at 0.88 s: not the paper's timeline. Played 5× slower
  // (split at 4.4 s, second split at ~9.6 s, 26 s long) it is.
  ValidateJob job;
  job.paper_preset = "paper_bed";
  job.simulation.inputs = {base().string()};
  job.output = (dir_.path() / "paper_fast").string();
  job.quiet = true;
  gd::Provenance p;
  p.tool = "validate";
  auto verdicts = [](const ValidateResult& r) {
    std::map<std::string, Verdict> v;
    for (const auto& f : r.facts) v[f.id] = f.verdict;
    return v;
  };
  auto fast = verdicts(run_validate_job(job, p));
  EXPECT_EQ(fast["fig1_cap_1.7s"], Verdict::Disagree);
  EXPECT_EQ(fast["fig1_joined_3.7s"], Verdict::NotComparable);  // the clip ends at 2.6 s
  EXPECT_EQ(fast["fig1_detached_7.5s"], Verdict::Agree);
  // The synthetic bulk only jitters: no 20 mm/s around the droplet. (Whether its random
  // vorticity extremes happen to have opposite signs left and right is a coin flip of the
  // noise, so fig1b_vortices is not asserted here.)
  EXPECT_EQ(fast["fig1b_speed_20mm_s"], Verdict::Disagree);
  const fs::path slow = copy("paper_slow");
  gd::validate::test::retime(slow, 5.0);
  job.simulation.inputs = {slow.string()};
  job.output = (dir_.path() / "paper_slow_report").string();
  auto s = verdicts(run_validate_job(job, p));
  for (const char* f :
       {"fig1_cap_1.7s", "fig1_joined_3.7s", "fig1_detached_7.5s", "fig1_second_split_11.2s"})
    EXPECT_EQ(s[f], Verdict::Agree) << f;
  EXPECT_EQ(s["fig1b_speed_20mm_s"], Verdict::NotComparable);  // no PIV
  EXPECT_TRUE(fs::exists(dir_.path() / "paper_slow_report" / "index.html"));
  job.paper_preset = "fig9";
  try {
    run_validate_job(job, p);
    FAIL() << "unknown preset accepted";
  } catch (const gd::Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
}

// The paper's sequence on any bed (--paper split): the synthetic droplet sinks, spreads and splits
// in two, so those facts agree and each other fact has a verdict or a reason; the same case with
// its split removed disagrees on the split and agrees that it sinks.
TEST_F(ValidateCases, PaperFactsOfTheSplitSequence) {
  ValidateJob job;
  job.paper_preset = "split";
  job.simulation.inputs = {base().string()};
  job.output = (dir_.path() / "paper_split").string();
  job.quiet = true;
  gd::Provenance p;
  p.tool = "validate";
  const auto facts = [](const ValidateResult& r) {
    std::map<std::string, gd::validate::Fact> v;
    for (const auto& f : r.facts) v[f.id] = f;
    return v;
  };
  auto f = facts(run_validate_job(job, p));
  for (const char* id : {"split_sinks", "split_cap_edges", "split_band_thins", "split_vortices",
                         "split_immobile_zone", "split_binary"}) {
    ASSERT_TRUE(f.count(id)) << id;
    EXPECT_TRUE(f[id].verdict != Verdict::NotComparable || !f[id].reason.empty()) << id;
  }
  EXPECT_EQ(f["split_sinks"].verdict, Verdict::Agree) << f["split_sinks"].observed;
  EXPECT_EQ(f["split_binary"].verdict, Verdict::Agree) << f["split_binary"].observed;
  EXPECT_EQ(f["split_cap_edges"].verdict, Verdict::Agree) << f["split_cap_edges"].observed;
  // Its split removed from the track output: no binary split.
  const fs::path nosplit = copy("paper_split_none");
  gd::validate::test::edit_summary(nosplit / "track", [](nlohmann::json& j) {
    j["splits"] = nlohmann::json::array();
    for (auto& r : j["repetitions"]) r["splits"] = nlohmann::json::array();
  });
  job.simulation.inputs = {nosplit.string()};
  job.output = (dir_.path() / "paper_split_none_report").string();
  auto g = facts(run_validate_job(job, p));
  EXPECT_EQ(g["split_binary"].verdict, Verdict::Disagree) << g["split_binary"].observed;
  EXPECT_EQ(g["split_sinks"].verdict, Verdict::Agree);
}

// The zone before the split (--paper split) is judged on the times before it: a zone that forms
// only shortly before the split counts, one quiet snapshot does not, and without any vortex pair
// there is no verdict.
TEST(PaperFacts, TheZoneBeforeTheSplitIsLookedForAtEveryTimeBeforeIt) {
  using gd::validate::ZoneSample;
  const auto judge = [](std::vector<ZoneSample> z) {
    gd::validate::Fact f;
    gd::validate::judge_zone_before_split(z, f);
    return f;
  };
  std::vector<ZoneSample> late;  // moving bulk under it until the last two times
  for (int i = 1; i <= 10; ++i) late.push_back({0.1 * i, i >= 9 ? 3.0 : 12.0, 20.0, ""});
  const auto f = judge(late);
  EXPECT_EQ(f.verdict, Verdict::Agree) << f.observed;
  EXPECT_NE(f.observed.find("2 of 10"), std::string::npos) << f.observed;
  EXPECT_NE(f.observed.find("at 0.90 s"), std::string::npos) << f.observed;
  std::vector<ZoneSample> once = late;  // one quiet snapshot
  once[9].below_speed = 12.0;
  EXPECT_EQ(judge(once).verdict, Verdict::Disagree) << judge(once).observed;
  std::vector<ZoneSample> gaps = late;  // the two quiet times apart: no zone
  gaps[8].below_speed = 12.0;
  gaps[6].below_speed = 3.0;
  EXPECT_EQ(judge(gaps).verdict, Verdict::Disagree);
  // A time without a vortex pair is skipped: the two quiet times around it are in a row.
  std::vector<ZoneSample> skip = late;
  skip[8] = {0.9, 0, 0, "no vorticity extremes found"};
  skip[9].below_speed = 3.0;
  skip[7].below_speed = 3.0;
  EXPECT_EQ(judge(skip).verdict, Verdict::Agree) << judge(skip).observed;
  std::vector<ZoneSample> none(3, {0.1, 0, 0, "no vorticity extremes found"});
  const auto g = judge(none);
  EXPECT_EQ(g.verdict, Verdict::NotComparable);
  EXPECT_EQ(g.reason, "no vorticity extremes found");
  EXPECT_EQ(judge({}).verdict, Verdict::NotComparable);
}

// ------------------------------------------------------------------- the CLI and bad input

std::string validate_cmd(const std::string& args) {
  return gd::test::tool("validate").string() + " -q " + args;
}

TEST_F(ValidateCases, BadInputIsAOneLineErrorAndLeavesNothing) {
  const fs::path out = dir_.path() / "report";
  auto expect_error = [&](const std::string& args, const std::string& message) {
    const auto r = gd::test::run_command(validate_cmd(args + " -o " + out.string()));
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("validate: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
    for (const auto& e : fs::directory_iterator(dir_.path()))
      EXPECT_NE(e.path().filename().string().rfind("report.partial", 0), 0u) << args;
  };
  const std::string b = base().string();
  {  // Time origin footage: a case whose frames start 100 s after the other's.
    const fs::path late = copy("late2");
    gd::validate::test::offset_time(late / "track", 100.0);
    expect_error(late.string() + " " + b + " --time-origin footage", "do not overlap in time");
  }
  {  // Missing and half-written outputs.
    const fs::path c = copy("nomasks");
    fs::remove(c / "track" / "masks.h5");
    expect_error(c.string() + " " + b, "masks.h5: missing");
    const fs::path h = copy("half");
    fs::rename(h, dir_.path() / "half.partial-Ab12Cd");  // as core's writers name it
    expect_error((dir_.path() / "half").string() + " " + b, "half-written");
    const fs::path cut = copy("cut");
    std::ifstream in(cut / "track" / "edges.csv");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::ofstream(cut / "track" / "edges.csv") << text.substr(0, text.size() - 7);
    expect_error(cut.string() + " " + b, "edges.csv");
  }
  {  // A tolerance file with an unknown metric.
    std::ofstream(dir_.path() / "tol.toml") << "alpha_rms = 3\n";
    expect_error(b + " " + b + " --tolerances " + (dir_.path() / "tol.toml").string(),
                 "alpha_rms: unknown metric tolerance (did you mean 'alpha_rms_deg'?)");
  }
  {  // Footage without its calibration.
    expect_error(b + " " + (base() / "clip.avi").string(), "experiment.calibration: missing");
  }
  {  // Something that exists under the report's name is not touched by a failing run.
    fs::create_directory(out);
    std::ofstream(out / "mine.txt") << "keep";
    const auto r = gd::test::run_command(validate_cmd(b + " /nonexistent -o " + out.string()));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_TRUE(fs::exists(out / "mine.txt"));
    // Nor by a run that would succeed: only an earlier report is replaced.
    const auto ok = gd::test::run_command(validate_cmd(b + " " + b + " -o " + out.string()));
    EXPECT_EQ(ok.exit_code, 1);
    EXPECT_NE(ok.err.find("is not a validate report"), std::string::npos) << ok.err;
    EXPECT_TRUE(fs::exists(out / "mine.txt"));
    fs::remove_all(out);
  }
}

TEST_F(ValidateCases, TheCliWritesAReportThatRendersOffline) {
  const fs::path out = dir_.path() / "cli_report";
  const auto r = gd::test::run_command(
      validate_cmd(base().string() + " " + base().string() + " --paper fig1 -o " + out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("trajectory_rms: agree"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report: " + out.string() + "/index.html"), std::string::npos) << r.out;
  const json doc = gd::read_json(out / "metrics.json");
  EXPECT_EQ(doc["summary"]["agree"], 11);
  EXPECT_EQ(doc["paper"]["preset"], "fig1");
  EXPECT_TRUE(doc["provenance"]["command_line"].get<std::string>().find("--paper fig1") !=
              std::string::npos);
  // Every image and link of the page exists, and none leaves the folder (no network).
  std::ifstream in(out / "index.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::regex ref("(src|href)=\"([^\"]+)\"");
  int images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator();
       ++it) {
    const std::string target = (*it)[2];
    EXPECT_EQ(target.find("://"), std::string::npos) << target;
    EXPECT_TRUE(fs::exists(out / target)) << target;
    images += (*it)[1] == "src";
  }
  EXPECT_GE(images, 6);
  // It reads unaided: what each side is, every compared value with its unit and tolerance
  // ("0.000 mm (2.000 mm)"), the tolerances as a table and not as raw JSON, and a caption that
  // promises no band where a side has one repetition.
  EXPECT_NE(html.find("<h2>Sides</h2>"), std::string::npos);
  EXPECT_NE(html.find("1 repetition,"), std::string::npos);
  EXPECT_TRUE(std::regex_search(html, std::regex(R"(<td>[0-9.]+ mm \([0-9.]+ mm\)</td>)")));
  EXPECT_NE(html.find("<h2>Tolerances</h2>"), std::string::npos);
  EXPECT_NE(html.find("<code>trajectory_rms_mm</code></td><td>2</td>"), std::string::npos);
  EXPECT_EQ(html.find("{&quot;"), std::string::npos);
  EXPECT_EQ(html.find("± std band"), std::string::npos);
  EXPECT_NE(html.find("no spread to draw"), std::string::npos);
  // Headless Chromium renders it.
  if (gd::test::run_command("command -v chromium").exit_code != 0)
    GTEST_SKIP()
        << "chromium not installed (scripts/install-deps installs it): render check skipped";
  const auto c = gd::test::run_command(
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
      "--user-data-dir=" +
      (dir_.path() / "chromium").string() + " --dump-dom file://" + (out / "index.html").string() +
      " 2>/dev/null");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("<h2>Metrics</h2>"), std::string::npos) << c.out.substr(0, 500);
  const auto shot = gd::test::run_command(
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
      "--user-data-dir=" +
      (dir_.path() / "chromium").string() +
      " --window-size=1300,3000 "
      "--screenshot=" +
      (dir_.path() / "shot.png").string() + " file://" + (out / "index.html").string() +
      " >/dev/null 2>&1");
  EXPECT_EQ(shot.exit_code, 0);
  EXPECT_GT(fs::file_size(dir_.path() / "shot.png"), 20000u);
}

TEST(Tolerances, ShippedFileIsTheDefaultsAndUnknownKeysAreNamed) {
  const auto shipped =
      Tolerances::from_toml((gd::test::source_dir() / "validate/default_tolerances.toml").string());
  EXPECT_EQ(shipped.to_json(), Tolerances{}.to_json());
  EXPECT_EQ(shipped.to_json().size(), Tolerances::keys().size() + 1);  // and "null"
  // The compiled-in null is the file's: a figure measured once lives in one place.
  EXPECT_EQ(shipped.null_rms, Tolerances::shipped_null());
  gd::test::TempDir tmp;
  for (auto [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"trajectory_rms_mm = 1.5\nmask_iou = 0.5\n", "did you mean 'mask_iou_min'"},
           {"[tolerances]\nvelocity_relativ = 0.2\n", "did you mean 'velocity_relative'"},
           {"split_time_s = -1\n", "split_time_s: must be a number"},
           {"mask_iou_min = 2\n", "mask_iou_min: must be within 0..1"},
           {"[null]\ntrajectory_rm = 1\n",
            "null.trajectory_rm: unknown metric (did you mean "
            "'trajectory_rms'"},
           {"[null]\nv_hor = -1\n", "null.v_hor: must be a number"},
           {"null = 3\n", "null: must be a table"},
           {"[null]\nrepetitions = 1.5\n", "null.repetitions: must be a whole number"}}) {
    std::ofstream(tmp / "t.toml") << text;
    try {
      (void)Tolerances::from_toml((tmp / "t.toml").string());
      FAIL() << text;
    } catch (const gd::Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  std::ofstream(tmp / "ok.toml") << "trajectory_rms_mm = 1.5\n";
  EXPECT_DOUBLE_EQ(Tolerances::from_toml((tmp / "ok.toml").string()).trajectory_rms_mm, 1.5);
  EXPECT_DOUBLE_EQ(Tolerances::from_toml((tmp / "ok.toml").string()).alpha_rms_deg, 5.0);
  // A [null] entry replaces the shipped one of its metric and leaves the others.
  std::ofstream(tmp / "null.toml")
      << "[tolerances]\nnull_factor = 3\n[null]\nv_hor = 0.25\nrepetitions = 5\n";
  const auto n = Tolerances::from_toml((tmp / "null.toml").string());
  EXPECT_DOUBLE_EQ(n.null_factor, 3.0);
  EXPECT_DOUBLE_EQ(n.null_repetitions, 5.0);
  EXPECT_DOUBLE_EQ(n.null_rms.at("v_hor"), 0.25);
  for (const auto& [id, v] : Tolerances::shipped_null())
    if (id != "v_hor") {
      EXPECT_DOUBLE_EQ(n.null_rms.at(id), v) << id;
    }
}

// Student's t against the tables (any statistics book): two-sided 95 %, 99 % and 99.9 % points
// for odd and even degrees of freedom, and the normal limit.
TEST(NullSpread, StudentsTMatchesTheTables) {
  const std::vector<std::tuple<double, int, double>> table = {
      {0.95, 1, 12.706}, {0.95, 2, 4.303},  {0.95, 4, 2.776},  {0.95, 7, 2.365},  {0.95, 30, 2.042},
      {0.99, 3, 5.841},  {0.99, 10, 3.169}, {0.999, 5, 6.869}, {0.999, 20, 3.850}};
  for (const auto& [p, dof, t] : table) {
    EXPECT_NEAR(student_t_quantile(p, dof), t, 1e-3) << p << " " << dof;
    EXPECT_NEAR(student_t_within(t, dof), p, 1e-4) << p << " " << dof;
  }
  EXPECT_NEAR(student_t_quantile(0.95, 2000), 1.960, 2e-3);
  EXPECT_TRUE(std::isinf(student_t_quantile(0.95, 0)));
}

// judge_against_null on metrics of known values: the tolerance is Student's t for the null's
// degrees of freedom × the spread × sqrt((1/n_sim + 1/n_exp)/2), floored where the metric has a
// floor, from the repetitions before the defaults, at the two-sided level 0.05/m for the m metrics
// judged; a metric without a null keeps its fixed verdict.
TEST(NullSpread, ToleranceIsTheSpreadsIntervalScaledToTheRepetitions) {
  auto metric = [](const std::string& id, double value, double fixed_tol) {
    Metric m;
    m.id = id;
    m.value = value;
    m.tolerance = fixed_tol;
    m.decide(id == "mask_iou");
    return m;
  };
  Tolerances tol;
  tol.null_rms = {{"v_hor", 0.1}, {"alpha_rms", 3.0}};
  tol.null_repetitions = 8;  // 7 degrees of freedom
  NullSpread reps;
  reps.metrics["trajectory_rms"] = {1.0, 3};
  reps.metrics["mask_iou"] = {0.02, 3};
  reps.metrics["v_hor"] = {0.3, 3};
  reps.dof = 2;  // three repetitions on one side
  std::vector<Metric> ms = {metric("trajectory_rms", 3.0, 2.0), metric("mask_iou", 0.80, 0.7),
                            metric("v_hor", 0.4, 0.1), metric("alpha_rms", 10.0, 5.0),
                            metric("vortex_centres", 12.0, 10.0)};
  const double f = std::sqrt((1.0 / 3 + 1.0 / 1) / 2);
  judge_against_null(ms, reps, tol, 3, 1);
  // Four metrics have a null: each at the two-sided level 0.05 / 4.
  const double t2 = student_t_quantile(1 - 0.05 / 4, 2), t7 = student_t_quantile(1 - 0.05 / 4, 7);
  EXPECT_NEAR(t2, 8.860, 1e-3);  // the table's 98.75 % point for 2 dof
  EXPECT_NEAR(ms[0].tolerance, t2 * 1.0 * f, 1e-12);
  EXPECT_EQ(ms[0].verdict, Verdict::Agree);  // 3.0 ≤ 7.2: the fixed 2.0 would have said no
  EXPECT_EQ(ms[0].detail["null"]["source"], "repetitions");
  EXPECT_EQ(ms[0].detail["null"]["dof"], 2);
  EXPECT_NEAR(ms[1].tolerance, 1.0 - t2 * 0.02 * f, 1e-12);
  EXPECT_EQ(ms[1].verdict, Verdict::Disagree);  // 0.80 < 0.855: IoU is "at least"
  // v_hor: the repetitions' 0.3 before the default 0.1, above the 0.5 mm/s floor.
  EXPECT_NEAR(ms[2].tolerance, std::max(0.5, t2 * 0.3 * f), 1e-12);
  EXPECT_EQ(ms[2].verdict, Verdict::Agree);
  EXPECT_NEAR(ms[3].tolerance, t7 * 3.0 * f, 1e-12);  // the default, with its own 7 dof
  EXPECT_EQ(ms[3].detail["null"]["source"], "default");
  EXPECT_EQ(ms[3].verdict, Verdict::Disagree);
  EXPECT_DOUBLE_EQ(ms[4].tolerance, 10.0);  // no null: fixed, verdict unchanged
  EXPECT_EQ(ms[4].verdict, Verdict::Disagree);
  EXPECT_FALSE(ms[4].detail.contains("null"));
  // Floors: a spread of 0 (identical repetitions) still leaves v_hor its 0.5 mm/s.
  std::vector<Metric> v = {metric("v_hor", 0.3, 0.1)};
  NullSpread zero;
  zero.metrics["v_hor"] = {0.0, 1};
  zero.dof = 2;
  judge_against_null(v, zero, tol, 2, 2);
  EXPECT_DOUBLE_EQ(v[0].tolerance, 0.5);
  EXPECT_EQ(v[0].verdict, Verdict::Agree);
  // null_factor scales the interval; 0 keeps the fixed tolerances, untouched.
  tol.null_factor = 0.5;
  std::vector<Metric> half = {metric("trajectory_rms", 3.0, 2.0)};
  judge_against_null(half, reps, tol, 3, 1);
  EXPECT_NEAR(half[0].tolerance, 0.5 * student_t_quantile(0.95, 2) * f, 1e-12);  // one metric
  tol.null_factor = 0;
  std::vector<Metric> f0 = {metric("trajectory_rms", 3.0, 2.0)};
  judge_against_null(f0, reps, tol, 3, 3);
  EXPECT_DOUBLE_EQ(f0[0].tolerance, 2.0);
  EXPECT_EQ(f0[0].verdict, Verdict::Disagree);
}

// The presets go by the same names as in `sim presets` (fig4_mu03) and by the paper's
// (fig4-mu0.3); an unknown one lists them.
TEST(PaperPresets, SimsNamesAndThePapersNamesAreOne) {
  EXPECT_EQ(gd::validate::canonical_preset("fig4_mu03"), "fig4_mu0.3");
  EXPECT_EQ(gd::validate::canonical_preset("fig4-mu0.3"), "fig4_mu0.3");
  EXPECT_EQ(gd::validate::canonical_preset("FIG5A"), "fig5a");
  try {
    (void)gd::validate::canonical_preset("fig9");
    FAIL() << "fig9 accepted";
  } catch (const gd::Error& e) {
    EXPECT_NE(std::string(e.what()).find("the presets: "), std::string::npos) << e.what();
  }
}

}  // namespace
