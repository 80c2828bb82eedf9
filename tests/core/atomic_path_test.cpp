// No partial outputs: an unfinished or interrupted writer leaves nothing under the final name.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "core/atomic_path.hpp"
#include "core/csv_writer.hpp"
#include "core/h5_file.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

TEST(AtomicPath, CommitRenamesAndUnwindRemoves) {
  TempDir tmp;
  {
    gd::AtomicPath p(tmp / "a.txt");
    EXPECT_EQ(p.partial().parent_path(), tmp.path());
    EXPECT_EQ(p.partial().filename().string().rfind("a.txt.partial-", 0), 0u);
    std::ofstream(p.partial()) << "x";
    p.commit();
  }
  EXPECT_TRUE(fs::exists(tmp / "a.txt"));
  {
    gd::AtomicPath p(tmp / "b.txt");
    std::ofstream(p.partial()) << "x";
  }  // not committed
  EXPECT_FALSE(fs::exists(tmp / "b.txt"));
  EXPECT_EQ(gd::test::list_files(tmp.path()), std::vector<std::string>{"a.txt"});
}

TEST(AtomicPath, PartialNamesAreUniquePerRun) {
  TempDir tmp;
  gd::AtomicPath a(tmp / "clip.avi", gd::AtomicPath::Kind::File, true);
  const std::string name = a.partial().filename().string();
  EXPECT_EQ(name.rfind("clip.partial-", 0), 0u);
  EXPECT_EQ(a.partial().extension(), ".avi");
  gd::AtomicPath b(tmp / "other.avi", gd::AtomicPath::Kind::File, true);
  EXPECT_NE(a.partial(), b.partial());
}

TEST(AtomicPath, DirectoryReplacesOldOutputOnlyOnCommit) {
  TempDir tmp;
  {
    gd::AtomicPath d(tmp / "out/", gd::AtomicPath::Kind::Directory);
    std::ofstream(d.partial() / "old.csv") << "old";
    d.commit();
  }
  {
    gd::AtomicPath d(tmp / "out/", gd::AtomicPath::Kind::Directory);
    std::ofstream(d.partial() / "new.csv") << "new";
    EXPECT_TRUE(fs::exists(tmp / "out/old.csv"));  // still the old result while working
  }
  EXPECT_TRUE(fs::exists(tmp / "out/old.csv"));  // failed run: old result untouched
  {
    gd::AtomicPath d(tmp / "out", gd::AtomicPath::Kind::Directory);
    std::ofstream(d.partial() / "new.csv") << "new";
    d.commit();
  }
  EXPECT_EQ(gd::test::list_files(tmp / "out"),
            (std::vector<std::string>{".granudrop-output", "new.csv"}));
}

TEST(AtomicPath, MissingOutputFolderIsAnError) {
  TempDir tmp;
  EXPECT_THROW(gd::AtomicPath(tmp / "no/such/dir/x.h5"), std::exception);
}

// A writer process killed (SIGKILL, no unwinding) halfway leaves no file under the final name.
TEST(AtomicPath, KilledWriterLeavesNoFinalFile) {
  TempDir tmp;
  const fs::path ready = tmp / "ready";
  for (const char* name : {"field.h5", "table.csv"}) {
    const fs::path out = tmp / name;
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      gd::Provenance prov;
      prov.tool = "test";
      if (std::string(name).ends_with(".h5")) {
        gd::H5Writer w(out, prov);
        std::vector<double> v(1000, 1.0);
        w.write("a", v, "m");
        std::ofstream(ready) << 1;
        ::pause();
      } else {
        gd::CsvWriter w(out, prov, {"a_m"});
        w.row({1.0});
        std::ofstream(ready) << 1;
        ::pause();
      }
      ::_exit(0);
    }
    ASSERT_TRUE(gd::test::wait_for_file(ready));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_FALSE(fs::exists(out)) << name;
    fs::remove(ready);
  }
}

}  // namespace
