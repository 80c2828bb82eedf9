// Derived files are bound to their footage (core/footage_fingerprint.hpp): zone and validate
// refuse a PIV file of other footage beside a track folder (once, validate took an unrelated
// vortex pair's field.h5 from a parent folder for both sides and printed "agree" on every PIV
// metric; zone accepted the PIV of a 512×512 clip against a 512×384 video), with one line naming
// both files and nothing written; a PIV file in a parent folder is never picked up; the same
// footage under another name, frame range or stride still pairs.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/footage_fingerprint.hpp"
#include "tests/support/test_support.hpp"

namespace gd {
namespace {

namespace fs = std::filesystem;
using gd::test::run_command;
using gd::test::TempDir;
using gd::test::tool;

std::string t(const char* name) {
  return tool(name).string();
}

class FootageBinding : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const fs::path clip = gd::test::source_dir() / "data_samples/sim_clip/clip.avi";
    fs::copy_file(clip, *dir_ / "a.avi");
    // Other footage of the same frame size and length: the check is by content, not by size.
    const FootageFingerprint fa = fingerprint_footage({(*dir_ / "a.avi").string()});
    const auto b =
        run_command(t("synthclip") + " -q -o " + (*dir_ / "b.avi").string() + " --size " +
                    std::to_string(fa.width) + "," + std::to_string(fa.height) + " --frames " +
                    std::to_string(fa.frames) + " --field vortex");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    for (const char* c : {"a", "b"}) {
      const std::string clip_path = (*dir_ / (std::string(c) + ".avi")).string();
      const auto p = run_command(t("piv") + " -q " + clip_path + " --scale 0.13 --fps 50 -o " +
                                 (*dir_ / (std::string(c) + "_field.h5")).string());
      ASSERT_EQ(p.exit_code, 0) << p.err;
    }
    const auto tr = run_command(t("track") + " -q " + (*dir_ / "a.avi").string() +
                                " --scale 0.13 --fps 50 -o " + (*dir_ / "a_track").string());
    ASSERT_TRUE(tr.exit_code == 0 || tr.exit_code == 3) << tr.err;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static fs::path at(const std::string& name) { return *dir_ / name; }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> FootageBinding::dir_;

TEST_F(FootageBinding, TheFingerprintIsOfTheFootageNotItsName) {
  const auto a = fingerprint_footage({at("a.avi").string()});
  fs::copy_file(at("a.avi"), at("renamed.avi"), fs::copy_options::overwrite_existing);
  const auto r = fingerprint_footage({at("renamed.avi").string()});
  const auto b = fingerprint_footage({at("b.avi").string()});
  EXPECT_TRUE(a.same_footage(r));
  EXPECT_FALSE(a.same_footage(b));
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.frames, b.frames);
  const auto back = FootageFingerprint::from_json(a.to_json());
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(back->same_footage(a));
  EXPECT_FALSE(FootageFingerprint::from_json("").has_value());
  EXPECT_FALSE(FootageFingerprint::from_json("{\"width\": 3}").has_value());
}

TEST_F(FootageBinding, ZoneRefusesThePivOfOtherFootage) {
  const fs::path out = at("zone_b");
  const auto r = run_command(t("zone") + " -q --piv " + at("b_field.h5").string() + " --track " +
                             at("a_track").string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("b_field.h5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("a_track"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not from the footage"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // Its own footage's PIV, and a PIV of the same clip over a part of it, pair.
  const auto ok = run_command(t("zone") + " -q --piv " + at("a_field.h5").string() + " --track " +
                              at("a_track").string() + " -o " + at("zone_a").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const auto part =
      run_command(t("piv") + " -q " + at("a.avi").string() +
                  " --scale 0.13 --fps 50 --stride 2 --first 4 -o " + at("a_part.h5").string());
  ASSERT_EQ(part.exit_code, 0) << part.err;
  const auto ok2 = run_command(t("zone") + " -q --piv " + at("a_part.h5").string() + " --track " +
                               at("a_track").string() + " -o " + at("zone_a2").string());
  EXPECT_EQ(ok2.exit_code, 0) << ok2.err;
}

TEST_F(FootageBinding, ValidateRefusesAForeignFieldAndNeverLooksInAParentFolder) {
  // A track folder with a foreign field.h5 inside it: refused, naming both.
  const fs::path side = at("side_foreign");
  fs::create_directories(side);
  fs::copy(at("a_track"), side / "track", fs::copy_options::recursive);
  fs::copy_file(at("b_field.h5"), side / "track" / "field.h5");
  const auto r = run_command(t("validate") + " " + (side / "track").string() + " " +
                             at("a_track").string() + " -o " + at("rep1").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("not from the footage"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(at("rep1")));
  // The foreign field.h5 one level up from a track folder is not taken: validate runs on the
  // track outputs alone and its PIV metrics say they had no PIV.
  const fs::path up = at("side_up");
  fs::create_directories(up);
  fs::copy(at("a_track"), up / "track", fs::copy_options::recursive);
  fs::copy_file(at("b_field.h5"), up / "field.h5");
  const auto v = run_command(t("validate") + " " + (up / "track").string() + " " +
                             at("a_track").string() + " -o " + at("rep2").string());
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE((v.out + v.err).find("piv_rms: not comparable: no PIV on the simulation side"),
            std::string::npos)
      << v.out << v.err;
}

}  // namespace
}  // namespace gd
