// gas.Umf = "measure" (sim/io/umf_cache.hpp): the first run sweeps the `ci` bed and caches its
// Umf beside the packing, the next one reuses it, a changed gas key or a damaged entry sweeps
// again, --no-cache writes nothing; run.h5 records the Umf and where it came from.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "sim/io/umf_cache.hpp"
#include "sim/scene/scenario.hpp"
#include "tests/support/test_support.hpp"

extern char** environ;

namespace gd::sim {
namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

fs::path ci_preset() {
  return gd::test::source_dir() / "sim/scene/presets/ci.toml";
}

// A short sweep (5 points, 0.02 s each: about a second on 2 cores) and a 0.01 s run.
const std::string kMeasure =
    " --set gas.Umf=measure --set umf.u_max=2.0 --set umf.u_min=0.6 --set umf.points=5"
    " --set umf.relax=0.02 --set run.duration=0.01 --set output.snapshot_interval=0.005";

gd::test::ProcessResult sim(const std::string& args) {
  return gd::test::run_command(gd::test::tool("sim").string() + " " + args);
}

std::vector<fs::path> umf_entries(const fs::path& dir) {
  std::vector<fs::path> v;
  if (!fs::is_directory(dir)) return v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("umf-", 0) == 0) v.push_back(e.path());
  return v;
}

pid_t spawn_shell(const std::string& cmd, const fs::path& log) {
  const std::string line = "exec " + cmd + " > " + log.string() + " 2>&1";
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  pid_t pid = -1;
  return posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) == 0
             ? pid
             : -1;
}

std::string run_args(const TempDir& tmp, const std::string& out, const std::string& extra = "") {
  return "run " + ci_preset().string() + " -o " + (tmp / out).string() + " --cache-dir " +
         (tmp / "cache").string() + kMeasure + extra;
}

TEST(UmfCache, FirstRunMeasuresTheNextReusesAChangedGasKeyMeasuresAgain) {
  TempDir tmp;
  const auto a = sim(run_args(tmp, "a.h5"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("m/s measured"), std::string::npos) << a.err;
  ASSERT_EQ(umf_entries(tmp / "cache").size(), 1u);
  const UmfRecord ra = read_umf_record(tmp / "a.h5");
  EXPECT_EQ(ra.source, "measured");
  ASSERT_GT(ra.umf, 0.6);
  ASSERT_LT(ra.umf, 5.0);
  EXPECT_GT(ra.mean_eps, 0.3);
  EXPECT_LT(ra.mean_eps, 0.7);
  EXPECT_DOUBLE_EQ(ra.U_over_Umf, 0.95);
  EXPECT_EQ(ra.key_hash.size(), 16u);

  // `sim check` says what the next run will do: use the cached value.
  const auto c = sim("check " + ci_preset().string() + " --no-estimate --cache-dir " +
                     (tmp / "cache").string() + kMeasure);
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["gas"]["Umf"]["source"], "cached");
  EXPECT_EQ(j["gas"]["Umf"]["value_m_s"].get<double>(), ra.umf);

  const auto b = sim(run_args(tmp, "b.h5"));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(b.err.find("from the cache"), std::string::npos) << b.err;
  EXPECT_EQ(b.err.find("measured"), std::string::npos) << b.err;
  EXPECT_EQ(b.err.find("sim umf"), std::string::npos) << "no sweep progress expected";
  const UmfRecord rb = read_umf_record(tmp / "b.h5");
  EXPECT_EQ(rb.source, "cached");
  EXPECT_EQ(rb.umf, ra.umf);  // bit for bit: %.17g round-trips
  EXPECT_EQ(rb.key_hash, ra.key_hash);

  // A gas key the sweep depends on: a new entry, a new measurement.
  const auto d = sim(run_args(tmp, "d.h5", " --set gas.eps_clamp=0.3"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.err.find("m/s measured"), std::string::npos) << d.err;
  EXPECT_EQ(umf_entries(tmp / "cache").size(), 2u);
  EXPECT_EQ(read_umf_record(tmp / "d.h5").source, "measured");
}

// The resolved scenario: U from the record, "measure" gone, the source kept for the run file.
TEST(UmfCache, TheResolvedScenarioCarriesTheValueAsOverrides) {
  const Scenario sc0 = load_scenario(ci_preset(), {"gas.Umf=measure"});
  EXPECT_TRUE(sc0.umf.measure);
  EXPECT_EQ(sc0.gas.U, 0.0);
  UmfRecord r;
  r.source = "cached";
  r.umf = 1.2345678901234567;
  r.mean_eps = 0.47;
  r.key_hash = "0123456789abcdef";
  const Scenario sc = with_umf(sc0, r);
  EXPECT_FALSE(sc.umf.measure);
  EXPECT_EQ(sc.umf.source, "cached");
  EXPECT_EQ(sc.gas.Umf, r.umf);
  EXPECT_DOUBLE_EQ(sc.gas.U, 0.95 * r.umf);
  // What a resumed run re-parses from run.h5: the same scenario.
  const Scenario again = parse_scenario(sc.text, "stored", split_overrides(sc.overrides_text()));
  EXPECT_EQ(again.gas.U, sc.gas.U);
  const auto attrs = umf_attributes(sc, r);
  EXPECT_EQ(attrs.at(kUmfAttrSource), "cached");
  EXPECT_EQ(std::stod(attrs.at(kUmfAttrValue)), r.umf);
  EXPECT_EQ(attrs.at(kUmfAttrKey), r.key_hash);
  // "measure" needs U_over_Umf; an unknown word is refused naming the key.
  EXPECT_THROW(parse_scenario("[gas]\nmodel = \"vans\"\nU = 1.0\nUmf = \"measure\"\n", "s"), Error);
  try {
    parse_scenario("[gas]\nmodel = \"vans\"\nU_over_Umf = 0.9\nUmf = \"later\"\n", "s.toml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml: gas.Umf"), std::string::npos) << e.what();
  }
}

TEST(UmfCache, ACorruptEntryIsReportedAndMeasuredAgain) {
  TempDir tmp;
  const auto a = sim(run_args(tmp, "a.h5"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto entries = umf_entries(tmp / "cache");
  ASSERT_EQ(entries.size(), 1u);
  const double first = read_umf_record(tmp / "a.h5").umf;
  for (const std::string junk :
       {"{\"format\": \"granudrop umf cache 1\", \"umf_m_s\": ", "not json at all"}) {
    std::ofstream(entries[0], std::ios::trunc) << junk;
    const auto b = sim(run_args(tmp, "b.h5"));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.err.find("warning"), std::string::npos) << b.err;
    EXPECT_NE(b.err.find("corrupt Umf cache entry"), std::string::npos) << b.err;
    EXPECT_NE(b.err.find("m/s measured"), std::string::npos) << b.err;
    const UmfRecord rb = read_umf_record(tmp / "b.h5");
    EXPECT_EQ(rb.source, "measured");
    EXPECT_EQ(rb.umf, first);  // the same packing and sweep: the same bits
    fs::remove(tmp / "b.h5");
    fs::remove(tmp / "b.xdmf");
  }
  // The entry was rewritten whole: the next run reads it.
  const auto c = sim(run_args(tmp, "c.h5"));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.err.find("from the cache"), std::string::npos) << c.err;
  // An entry whose value is not a velocity is not used either, nor one with a digit changed
  // into another valid velocity (its checksum tells), nor one without a checksum.
  const auto original = nlohmann::json::parse(std::ifstream(entries[0]));
  const double v = original["umf_m_s"].get<double>();
  for (const double edited : {-1.0, v + 0.01, v}) {
    auto j = original;
    j["umf_m_s"] = edited;
    if (edited == v) j.erase("checksum");
    std::ofstream(entries[0], std::ios::trunc) << j.dump();
    const auto d = sim("check " + ci_preset().string() + " --no-estimate --cache-dir " +
                       (tmp / "cache").string() + kMeasure);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const auto cj = nlohmann::json::parse(d.out);
    EXPECT_EQ(cj["gas"]["Umf"]["source"], "will be measured") << edited;
    const std::string note = cj["gas"]["Umf"]["note"].get<std::string>();
    EXPECT_NE(note.find(edited == v ? "no checksum" : "damaged"), std::string::npos) << note;
  }
}

// A measured run killed mid-way and resumed: the same U (from the stored overrides, no second
// sweep) and the same umf_* attributes in the assembled file.
TEST(UmfCache, AResumedRunKeepsItsMeasuredUmf) {
  TempDir tmp;
  const std::string part = (tmp / "part.h5").string();
  const std::string cmd =
      gd::test::tool("sim").string() + " " +
      run_args(tmp, "part.h5", " --set run.duration=0.1 --set output.checkpoint_interval=0.005");
  const pid_t pid = spawn_shell(cmd, tmp / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(gd::test::wait_for_file(tmp / "part.h5.parts" / "segment-000003.h5"));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before it could be killed";
  const auto r = sim("run --resume " + part);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("Umf"), std::string::npos) << "no sweep on resume: " << r.err;
  const auto entries = umf_entries(tmp / "cache");
  ASSERT_EQ(entries.size(), 1u);
  const auto j = nlohmann::json::parse(std::ifstream(entries[0]));
  const H5Reader h(part);
  ASSERT_TRUE(h.has_attribute("/", kUmfAttrSource));  // written by the resuming process
  const UmfRecord rec = read_umf_record(part);
  EXPECT_EQ(rec.source, "measured");
  EXPECT_EQ(rec.umf, j["umf_m_s"].get<double>());
  EXPECT_EQ(entries[0].filename().string(), "umf-" + rec.key_hash + ".json");
}

TEST(UmfCache, NoCacheMeasuresAndWritesNothing) {
  TempDir tmp;
  fs::create_directories(tmp / "cache");
  const auto a = sim(run_args(tmp, "a.h5", " --no-cache"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("m/s measured"), std::string::npos) << a.err;
  EXPECT_EQ(a.err.find("cached in"), std::string::npos) << a.err;
  EXPECT_TRUE(gd::test::list_files(tmp / "cache").empty());
  EXPECT_EQ(read_umf_record(tmp / "a.h5").source, "measured");
}

TEST(UmfCache, GivenUmfIsRecordedAndBadValuesNameTheKey) {
  TempDir tmp;
  const auto a = sim("run " + ci_preset().string() + " -q -o " + (tmp / "a.h5").string() +
                     " --no-cache --set run.duration=0.002 --set output.snapshot_interval=0.001"
                     " --set packing.method=lattice --set droplet.enabled=false");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const UmfRecord r = read_umf_record(tmp / "a.h5");
  EXPECT_EQ(r.source, "given");
  EXPECT_DOUBLE_EQ(r.umf, 1.54);  // the preset's
  const std::string check = "check " + ci_preset().string() + " --no-estimate --no-cache";
  const auto bad = sim(check + " --set gas.Umf=soon");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("gas.Umf"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("\"measure\""), std::string::npos) << bad.err;
  const auto bad_points = sim(check + " --set gas.Umf=measure --set umf.points=1");
  EXPECT_NE(bad_points.exit_code, 0);
  EXPECT_NE(bad_points.err.find("umf.points"), std::string::npos) << bad_points.err;
  // A run that cannot write its output fails before the sweep, leaving nothing.
  fs::create_directories(tmp / "taken.h5");
  const auto clash = sim("run " + ci_preset().string() + " -o " + (tmp / "taken.h5").string() +
                         " --cache-dir " + (tmp / "cache").string() + kMeasure);
  EXPECT_NE(clash.exit_code, 0);
  EXPECT_EQ(clash.err.find("sim umf"), std::string::npos) << "no sweep expected: " << clash.err;
  EXPECT_TRUE(umf_entries(tmp / "cache").empty());
}

}  // namespace
}  // namespace gd::sim
