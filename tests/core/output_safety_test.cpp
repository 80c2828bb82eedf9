// Nothing lost, ever (docs/architecture.md, Safety of your data): folder outputs never replace
// what a tool did not write, a full disk is an error with nothing left under the output's name,
// the outputs of one run land together or not at all, and two processes writing one output
// clash loudly instead of losing a result.
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/gnuplot.hpp"
#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "core/output_lock.hpp"
#include "core/output_set.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// --------------------------------------------------------------- folder outputs (defect 1)

TEST(OutputSafety, FolderOutputRefusesAFolderWithOtherFiles) {
  TempDir tmp;
  fs::create_directory(tmp / "mine");
  write_text(tmp / "mine/thesis.tex", "years of work");
  const std::string e =
      error_of([&] { gd::AtomicPath d(tmp / "mine", gd::AtomicPath::Kind::Directory); });
  EXPECT_NE(e.find("did not write"), std::string::npos) << e;
  EXPECT_EQ(gd::test::list_files(tmp / "mine"), std::vector<std::string>{"thesis.tex"});
  EXPECT_EQ(gd::test::list_files(tmp.path()),
            (std::vector<std::string>{"mine", "mine/thesis.tex"}));
}

TEST(OutputSafety, FolderOutputAcceptsAnEmptyFolderAndItsOwnEarlierOutput) {
  TempDir tmp;
  fs::create_directory(tmp / "empty");
  {
    gd::OutputSet set("track");
    gd::AtomicPath d(tmp / "empty", gd::AtomicPath::Kind::Directory, false, &set);
    write_text(d.partial() / "edges.csv", "1");
    d.commit();
    set.commit();
  }
  {
    gd::OutputSet set("track");
    gd::AtomicPath d(tmp / "empty", gd::AtomicPath::Kind::Directory, false, &set);
    write_text(d.partial() / "edges.csv", "2");
    d.commit();
    set.commit();
  }
  std::ifstream f(tmp / "empty/edges.csv");
  std::string v;
  f >> v;
  EXPECT_EQ(v, "2");
  // Another tool's output folder is not this tool's to replace.
  gd::OutputSet other("synthclip");
  const std::string e =
      error_of([&] { other.declare(tmp / "empty", gd::AtomicPath::Kind::Directory); });
  EXPECT_NE(e.find("output of 'track'"), std::string::npos) << e;
}

// A file the user put into (or edited inside) an earlier output folder is theirs: the folder is
// not replaced, with a message naming the file, in every place a file can sit (fault 7).
TEST(OutputSafety, FolderOutputKeepsAUsersFileInsideAnEarlierOutput) {
  auto write_output = [](const fs::path& dir, const std::string& v) {
    gd::OutputSet set("track");
    gd::AtomicPath d(dir, gd::AtomicPath::Kind::Directory, false, &set);
    write_text(d.partial() / "summary.json", v);
    fs::create_directories(d.partial() / "rep-1/plots");
    write_text(d.partial() / "rep-1/edges.csv", v);
    d.commit();
    set.commit();
  };
  struct Case {
    std::string what;
    std::function<void(const fs::path&)> touch;
    std::string named;
  };
  const std::vector<Case> cases{
      {"a note at the top", [](const fs::path& d) { write_text(d / "notes.txt", "mine"); },
       "notes.txt (not written by track)"},
      {"a note in a subfolder",
       [](const fs::path& d) { write_text(d / "rep-1/plots/mine.png", "x"); },
       "rep-1/plots/mine.png (not written by track)"},
      {"a folder of the user's", [](const fs::path& d) { fs::create_directory(d / "draft"); },
       "draft (not written by track)"},
      {"an edited result", [](const fs::path& d) { write_text(d / "rep-1/edges.csv", "edited"); },
       "rep-1/edges.csv (changed since track wrote it)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir tmp;
    write_output(tmp / "out", "1");
    write_output(tmp / "out", "2");  // its own earlier output, untouched: replaced
    c.touch(tmp / "out");
    const auto before = gd::test::list_files(tmp / "out");
    const std::string e = error_of([&] { write_output(tmp / "out", "3"); });
    EXPECT_NE(e.find(c.named), std::string::npos) << e;
    EXPECT_EQ(gd::test::list_files(tmp / "out"), before);
    EXPECT_EQ(gd::test::list_files(tmp.path()).size(), before.size() + 1);  // no partials
  }
  // Added while the new output was being written: caught at the commit, the old one kept.
  TempDir tmp;
  write_output(tmp / "out", "1");
  const std::string e = error_of([&] {
    gd::OutputSet set("track");
    gd::AtomicPath d(tmp / "out", gd::AtomicPath::Kind::Directory, false, &set);
    write_text(d.partial() / "summary.json", "2");
    write_text(tmp / "out/late.txt", "mine");
    d.commit();
    set.commit();
  });
  EXPECT_NE(e.find("late.txt (not written by track)"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(tmp / "out/late.txt"));
  // A marker from before the list (the tool's name alone) is accepted as it always was.
  TempDir old;
  fs::create_directory(old / "out");
  write_text(old / "out/.granudrop-output", "track\n");
  write_text(old / "out/summary.json", "0");
  write_output(old / "out", "1");
  EXPECT_TRUE(fs::exists(old / "out/rep-1/plots"));
}

TEST(OutputSafety, FolderOutputRefusesTheCurrentFolderItsParentsHomeAndAFile) {
  TempDir tmp;
  fs::create_directory(tmp / "work");
  write_text(tmp / "work/data.txt", "keep");
  write_text(tmp / "file.txt", "keep");
  const fs::path old = fs::current_path();
  fs::current_path(tmp / "work");
  for (const char* p : {".", "./", "..", "../work"}) {
    const std::string e = error_of([&] { gd::AtomicPath d(p, gd::AtomicPath::Kind::Directory); });
    EXPECT_NE(e.find("refusing"), std::string::npos) << p << ": " << e;
  }
  fs::current_path(old);
  const std::string e =
      error_of([&] { gd::AtomicPath d(tmp / "file.txt", gd::AtomicPath::Kind::Directory); });
  EXPECT_NE(e.find("not a folder"), std::string::npos) << e;
  const char* home = std::getenv("HOME");
  if (home && fs::is_directory(home)) {
    const std::string h = error_of([&] {
      gd::OutputSet s("t");
      s.declare(home, gd::AtomicPath::Kind::Directory);
    });
    EXPECT_FALSE(h.empty());
  }
  EXPECT_EQ(gd::test::list_files(tmp.path()),
            (std::vector<std::string>{"file.txt", "work", "work/data.txt"}));
}

TEST(OutputSafety, FileOutputNeverReplacesAFolder) {
  TempDir tmp;
  fs::create_directory(tmp / "field.h5");
  write_text(tmp / "field.h5/x", "keep");
  gd::Provenance prov;
  prov.tool = "test";
  const std::string e = error_of([&] { gd::H5Writer w(tmp / "field.h5", prov); });
  EXPECT_NE(e.find("is a folder"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(tmp / "field.h5/x"));
}

// --------------------------------------------------------------- one run, several outputs (4)

TEST(OutputSafety, TwoOutputsWithOnePathAreRefusedBeforeWork) {
  TempDir tmp;
  gd::OutputSet set("piv");
  set.declare(tmp / "f.csv", gd::AtomicPath::Kind::File);
  const std::string e = error_of([&] { set.declare(tmp / "./f.csv", gd::AtomicPath::Kind::File); });
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
}

TEST(OutputSafety, AnOutputThatIsAnInputIsRefused) {
  TempDir tmp;
  write_text(tmp / "in.png", "image");
  gd::OutputSet set("piv");
  set.add_input(tmp / "in.png");
  const std::string e = error_of([&] { set.declare(tmp / "in.png", gd::AtomicPath::Kind::File); });
  EXPECT_NE(e.find("input"), std::string::npos) << e;
  const std::string d = error_of([&] { set.declare(tmp.path(), gd::AtomicPath::Kind::Directory); });
  EXPECT_FALSE(d.empty());
}

TEST(OutputSafety, OutputsLandAllOrNone) {
  TempDir tmp;
  write_text(tmp / "a.csv", "old a");
  gd::Provenance prov;
  prov.tool = "piv";
  prov.outputs = std::make_shared<gd::OutputSet>("piv");
  {
    gd::CsvWriter a(tmp / "a.csv", prov, {"x_px"});
    a.row({1});
    a.commit();
    gd::CsvWriter b(tmp / "b.csv", prov, {"x_px"});
    b.row({2});
    b.commit();
    // Nothing under the final names before the set commits.
    std::ifstream f(tmp / "a.csv");
    std::string line;
    std::getline(f, line);
    EXPECT_EQ(line, "old a");
    EXPECT_FALSE(fs::exists(tmp / "b.csv"));
    // Something takes b's place meanwhile: the whole set must fail and put a back.
    fs::create_directory(tmp / "b.csv");
    write_text(tmp / "b.csv/someone", "else");
    EXPECT_THROW(prov.outputs->commit(), gd::Error);
  }
  std::ifstream f(tmp / "a.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "old a");
  prov.outputs.reset();
  EXPECT_EQ(gd::test::list_files(tmp.path()),
            (std::vector<std::string>{"a.csv", "b.csv", "b.csv/someone"}));
}

// --------------------------------------------------------------- concurrent writers (5)

TEST(OutputSafety, ASecondProcessWritingTheSameOutputFailsAtOnce) {
  TempDir tmp;
  const fs::path out = tmp / "field.h5", ready = tmp / "ready", go = tmp / "go";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int rc = 1;
    try {
      gd::Provenance prov;
      prov.tool = "test";
      gd::H5Writer w(out, prov);
      w.write("a", std::vector<double>(10, 1.0), "m");
      write_text(ready, "1");
      // Holds its lock until the parent has tried, however slowly a loaded machine gets there.
      gd::test::wait_for_file(go);
      w.commit();
      rc = 0;
    } catch (...) {
    }
    ::_exit(rc);
  }
  ASSERT_TRUE(gd::test::wait_for_file(ready));
  gd::Provenance prov;
  prov.tool = "test";
  const std::string e = error_of([&] { gd::H5Writer w(out, prov); });
  EXPECT_NE(e.find("another process (pid " + std::to_string(pid) + ")"), std::string::npos) << e;
  write_text(go, "1");
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // The first writer's result is there, whole, and its lock is gone.
  gd::H5Reader r(out);
  EXPECT_EQ(r.read<double>("a").size(), 10u);
  EXPECT_FALSE(fs::exists(gd::OutputLock::lock_path(out)));
}

TEST(OutputSafety, AKilledWritersLockAndPartialDoNotBlockTheNextRun) {
  TempDir tmp;
  const fs::path out = tmp / "t.csv", ready = tmp / "ready";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    gd::Provenance prov;
    prov.tool = "test";
    gd::CsvWriter w(out, prov, {"a_m"});
    w.row({1.0});
    write_text(ready, "1");
    ::pause();
    ::_exit(0);
  }
  ASSERT_TRUE(gd::test::wait_for_file(ready));
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  fs::remove(ready);
  gd::Provenance prov;
  prov.tool = "test";
  gd::CsvWriter w(out, prov, {"a_m"});
  w.row({2.0});
  w.commit();
  // The killed run's partial was cleared by the run that took the lock.
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{"t.csv"});
}

// --------------------------------------------------------------- full disk (2, 3)

// A tiny tmpfs, filled to the brim, mounted where the test runs as root; skipped otherwise.
class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "full-disk tests need root to mount a tmpfs";
    dir_ = tmp_.path() / "full";
    fs::create_directory(dir_);
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=256k") != 0)
      GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
    mounted_ = true;
    // Fill it, leaving a few KiB so that files can be created but not completed.
    std::ofstream f(dir_ / "ballast");
    std::string block(4096, 'x');
    for (int i = 0; i < 56; ++i) f << block;
  }
  void TearDown() override {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  // Nothing but the ballast may be left.
  void expect_clean(const std::string& what) {
    EXPECT_EQ(gd::test::list_files(dir_), std::vector<std::string>{"ballast"}) << what;
  }
  TempDir tmp_;
  fs::path dir_;
  bool mounted_ = false;
};

gd::Provenance test_prov() {
  gd::Provenance p;
  p.tool = "test";
  return p;
}

TEST_F(FullDisk, Hdf5WriterReportsNoSpaceAndLeavesNothing) {
  const std::string e = error_of([&] {
    gd::H5Writer w(dir_ / "f.h5", test_prov());
    std::vector<double> big(200000);
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = std::sin(double(i)) * 1e6;
    w.write("big", big, "m");
    auto app = w.appender<double>("rows", {64}, "m");
    std::vector<double> row(64, 1.0);
    for (int i = 0; i < 2000; ++i) app.append<double>(row);
    w.commit();
  });
  EXPECT_NE(e.find("no space left on device"), std::string::npos) << e;
  expect_clean("h5");
}

TEST_F(FullDisk, TextWritersReportNoSpaceAndLeaveNothing) {
  const std::string big(100000, 'a');
  std::string e = error_of([&] {
    gd::CsvWriter w(dir_ / "t.csv", test_prov(), {"a_m"});
    for (int i = 0; i < 20000; ++i) w.row({double(i) + 0.123456789});
    w.commit();
  });
  EXPECT_NE(e.find("no space left on device"), std::string::npos) << e;
  e = error_of([&] {
    gd::write_json(dir_ / "s.json", nlohmann::json{{"text", big}}, test_prov());
  });
  EXPECT_NE(e.find("no space left on device"), std::string::npos) << e;
  expect_clean("csv/json");
}

TEST_F(FullDisk, FrameSinksReportNoSpaceAndLeaveNothing) {
  cv::Mat noise(256, 256, CV_8UC1);
  cv::RNG rng(7);
  for (const char* name : {"frames/", "stack.tif", "clip.avi"}) {
    const std::string e = error_of([&] {
      auto sink = gd::create_frame_sink(dir_ / name, {50.0, ""});
      for (int i = 0; i < 20; ++i) {
        rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
        sink->write(noise);
      }
      sink->commit();
    });
    EXPECT_NE(e.find("no space left on device"), std::string::npos) << name << ": " << e;
    expect_clean(name);
  }
}

TEST_F(FullDisk, GnuplotFigureReportsNoSpace) {
  gd::GnuplotFigure fig(2000, 2000);
  fig << "set samples 200000"
      << "plot '+' using 1:(rand(0)) with dots";  // incompressible
  const std::string e = error_of([&] { fig.render_png(dir_ / "p.png"); });
  EXPECT_FALSE(e.empty());
  expect_clean("png");
}

}  // namespace
