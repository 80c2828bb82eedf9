// The presets the camera is meant to film (the paper's figures): each passes `sim check` and
// `sim presets` lists every one with its line.
#include <filesystem>

#include <gtest/gtest.h>

#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

TEST(RenderPresets, EveryPresetPassesSimCheckAndIsListed) {
  const fs::path dir = gd::test::source_dir() / "sim/scene/presets";
  const auto list = gd::test::run_command(gd::test::tool("sim").string() + " presets");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    const auto r = gd::test::run_command(gd::test::tool("sim").string() + " check --no-estimate " +
                                         e.path().string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"droplet\""), std::string::npos);
    EXPECT_NE(list.out.find(e.path().stem().string() + " "), std::string::npos) << list.out;
    ++n;
  }
  EXPECT_GE(n, 17);  // fig1, fig3, fig4 ×2, fig5 ×6, fig6 ×5, paper_bed, small_bed
}

}  // namespace
