// End-to-end chains as a user runs them: make footage for both sides, `validate` it (which
// repetitions track and piv on the footage through the libraries), and check the report and the
// verdicts. Each chain is one entry of kChains; the last one is the `ci` preset's (simulate,
// render, validate against the bundled reference).
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

struct Chain {
  std::string name;
  // Shell commands run in order; {bin} = build/bin, {src} = the source tree, {out} = the
  // chain's temporary folder.
  std::vector<std::string> steps;
  std::string validate_args;  // `validate` arguments; the report goes to {out}/report
  std::map<std::string, std::string> metric_verdicts;  // id → expected verdict
  std::map<std::string, std::string> fact_verdicts;
};

const std::vector<Chain> kChains = {
    {"synthetic_same_law",
     {"{bin}/synthclip -q --droplet split --frames 120 --seed 3 -o {out}/sim.avi",
      "{bin}/synthclip -q --droplet split --frames 120 --seed 4 -o {out}/exp.avi"},
     "--simulation {out}/sim.avi --simulation-scale 0.39 --experiment {out}/exp.avi "
     "--experiment-scale 0.39 --paper fig1 --tolerances {src}/tests/e2e/fixed_tolerances.toml",
     {{"mask_iou", "agree"},
      {"trajectory_rms", "agree"},
      {"alpha_rms", "agree"},
      {"alpha_asym", "agree"},
      {"split_count", "agree"},
      {"split_times", "agree"},
      {"v_vert", "agree"},
      {"v_hor", "agree"}},
     {{"fig1_cap_1.7s", "disagree"},           // the synthetic droplet splits at 0.88 s
      {"fig1_joined_3.7s", "not comparable"},  // the clip ends at 2.4 s
      {"fig1_detached_7.5s", "agree"}}},
    {"synthetic_other_scale",  // the simulation filmed at 0.26 mm/px, the experiment at 0.39
     {"{bin}/synthclip -q --droplet split --frames 120 --seed 3 --scale 0.26 --size 384,384 "
      "-o {out}/sim.avi",
      "{bin}/synthclip -q --droplet split --frames 120 --seed 4 -o {out}/exp.avi"},
     "--simulation {out}/sim.avi --simulation-scale 0.26 --experiment {out}/exp.avi "
     "--experiment-scale 0.39 --no-piv --tolerances {src}/tests/e2e/fixed_tolerances.toml",
     {{"mask_iou", "agree"},
      {"trajectory_rms", "agree"},
      {"alpha_rms", "agree"},
      {"alpha_asym", "agree"},
      {"split_count", "agree"},
      {"split_times", "agree"},
      {"v_vert", "agree"},
      {"v_hor", "agree"}},
     {}},
    {"synthetic_other_angle",
     {"{bin}/synthclip -q --droplet split --frames 120 --seed 3 -o {out}/sim.avi",
      "{bin}/synthclip -q --droplet split --frames 120 --seed 4 --alpha-asym 50 -o {out}/exp.avi"},
     "--simulation {out}/sim.avi --simulation-scale 0.39 --experiment {out}/exp.avi "
     "--experiment-scale 0.39 --no-piv --tolerances {src}/tests/e2e/fixed_tolerances.toml",
     {{"alpha_asym", "disagree"},
      {"alpha_rms", "disagree"},
      {"split_count", "agree"},
      {"piv_rms", "not comparable"}},
     {}},
    // The whole chain on the `ci` preset: the CFD-DEM simulation (gas and vibration) filmed while
    // it runs, then validated against the bundled reference, another repetition of the same
    // preset (seed 2, data_samples/ci_reference). Two repetitions of a 20 mm bed differ in their
    // noise (the bulk PIV fields and the small sideways spread disagree between seeds, measured
    // in bench/RESULTS.md), so only what the case is about is asserted: the droplet's shape and
    // leading edges agree, neither splits, and the 0.3 s clip is too short for Fig. 1's timeline.
    {"ci_preset",
     {"{bin}/sim -q run {src}/sim/scene/presets/ci.toml --no-cache -o {out}/run.h5 "
      "--render {out}/sim.avi --truth {out}/truth.h5 --scale 0.1"},
     "--simulation {out}/sim.avi --simulation-scale 0.1 --experiment "
     "{src}/data_samples/ci_reference/clip.avi --experiment-scale 0.1 --piv-stride 1 "
     "--piv-windows 32,16 --paper ci",
     {{"mask_iou", "agree"}, {"trajectory_rms", "agree"}, {"split_count", "agree"}},
     {{"fig1_cap_1.7s", "not comparable"}, {"fig1_detached_7.5s", "not comparable"}}},
};

std::string expand(std::string s, const fs::path& out) {
  const std::map<std::string, std::string> vars = {
      {"{bin}", GD_BIN_DIR}, {"{src}", GD_SOURCE_DIR}, {"{out}", out.string()}};
  for (const auto& [k, v] : vars)
    for (std::size_t p; (p = s.find(k)) != std::string::npos;) s.replace(p, k.size(), v);
  return s;
}

void PrintTo(const Chain& c, std::ostream* os) {
  *os << c.name;
}

class ChainTest : public ::testing::TestWithParam<Chain> {};

TEST_P(ChainTest, RunsAndReports) {
  const Chain& c = GetParam();
  gd::test::TempDir tmp;
  for (const auto& step : c.steps) {
    const auto r = gd::test::run_command(expand(step, tmp.path()));
    ASSERT_EQ(r.exit_code, 0) << step << "\n" << r.err;
  }
  const auto r = gd::test::run_command(
      expand("{bin}/validate -q " + c.validate_args + " -o {out}/report", tmp.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path rep = tmp / "report";
  for (const char* f : {"index.html", "metrics.json", "plots/alpha.png", "plots/alpha.svg"})
    EXPECT_TRUE(fs::exists(rep / f)) << f;
  const auto doc = gd::read_json(rep / "metrics.json");
  std::map<std::string, std::string> got;
  for (const auto& m : doc["metrics"]) got[m["id"]] = m["verdict"];
  for (const auto& [id, v] : c.metric_verdicts) EXPECT_EQ(got[id], v) << c.name << ": " << id;
  std::map<std::string, std::string> facts;
  if (doc.contains("paper"))
    for (const auto& f : doc["paper"]["facts"]) facts[f["id"]] = f["verdict"];
  for (const auto& [id, v] : c.fact_verdicts) EXPECT_EQ(facts[id], v) << c.name << ": " << id;
  // The footage was analysed into the report.
  EXPECT_TRUE(fs::exists(rep / "analysis/simulation/rep0/track/summary.json"));
}

INSTANTIATE_TEST_SUITE_P(Chains, ChainTest, ::testing::ValuesIn(kChains),
                         [](const auto& info) { return info.param.name; });

}  // namespace
