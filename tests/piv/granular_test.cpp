// PIV on real granular footage (black 6 mm beads ≈ 29 px) against manually tracked beads.
#include <cmath>
#include <cstdio>
#include <map>

#include "core/frame_source.hpp"
#include "piv/multipass.hpp"
#include "piv/piv_mask.hpp"
#include "tests/piv/csv_table.hpp"
#include "tests/support/test_support.hpp"

namespace gd::piv::test {
namespace {

struct Bead {
  double x, y;  // 0-based image px in frame A
  double dx, dy;
};

// Beads present in frames k and k+1 (linked by track_id), with their displacement.
std::vector<Bead> truth_displacements(const Table& t, int k, int category) {
  const int cf = t.col("frame"), cx = t.col("x_px"), cy = t.col("y_px"), cc = t.col("category"),
            ct = t.col("track_id");
  std::map<int, std::pair<double, double>> a, b;
  for (const auto& r : t.rows) {
    if (category >= 0 && static_cast<int>(r[cc]) != category) continue;
    // MATLAB 1-based pixel coordinates -> 0-based.
    if (static_cast<int>(r[cf]) == k) a[static_cast<int>(r[ct])] = {r[cx] - 1, r[cy] - 1};
    if (static_cast<int>(r[cf]) == k + 1) b[static_cast<int>(r[ct])] = {r[cx] - 1, r[cy] - 1};
  }
  std::vector<Bead> out;
  for (const auto& [id, p] : a)
    if (auto it = b.find(id); it != b.end())
      out.push_back({p.first, p.second, it->second.first - p.first, it->second.second - p.second});
  return out;
}

// Windows for 29 px beads moving up to ~21 px/frame: 128 px first (six times the largest
// displacement), then two passes at 64 px (about two bead diameters, 32 px spacing). The SNR
// test is off: MATPIV's SNR excludes a 7x7 box around the peak, but 29 px beads make peaks
// ~20 px wide, so the "secondary" maximum is the main peak's own flank and SNR ≈ 1.0–1.1 for
// correct vectors too. The flume base is masked with the dataset's mask.
TEST(PivGranular, BeadDisplacementsMatchTrackedBeads) {
  GD_REQUIRE_REAL(dir, "granular/beadtracking_bedload_black_transparent");
  auto src = open_frames((dir / "frames").string());
  std::vector<cv::Mat> frames;
  while (auto f = src->next()) frames.push_back(f->image);
  ASSERT_EQ(frames.size(), 20u);
  const Table t = read_csv((dir / "ground_truth/tracks_truth.csv").string());
  const cv::Mat mask = read_mask((dir / "sequence_base_mask.tif").string(), frames[0].size());
  PivSettings s;
  s.windows = {128, 64, 64};
  s.post.snr = 0;
  PivEngine e(frames[0].size(), s, mask);
  const WindowGrid& g = e.final_grid();
  std::vector<double> err, err_moving, truth_moving;
  std::size_t with_value = 0, measured = 0;
  for (int k = 0; k + 1 < static_cast<int>(frames.size()); ++k) {
    const VectorField f = e.process(frames[k], frames[k + 1]);
    const auto beads = truth_displacements(t, k, -1);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t q = f.index(i, j);
        if (f.flag[q] == VectorFlag::Masked) continue;
        ++measured;
        if (!has_value(f.flag[q])) continue;
        ++with_value;
        double sx = 0, sy = 0;
        int n = 0;
        for (const auto& bd : beads)
          if (bd.x >= g.x0(i) && bd.x < g.x0(i) + g.size && bd.y >= g.y0(j) &&
              bd.y < g.y0(j) + g.size)
            sx += bd.dx, sy += bd.dy, ++n;
        if (n == 0) continue;
        const double e_k = std::hypot(f.u[q] - sx / n, f.v[q] - sy / n);
        err.push_back(e_k);
        if (std::hypot(sx, sy) / n > 1.0) {
          err_moving.push_back(e_k);
          truth_moving.push_back(std::hypot(sx, sy) / n);
        }
      }
  }
  const double med = median(err), med_moving = median(err_moving);
  std::printf(
      "beadtracking: median |error| %.3f px over %zu windows with beads (19 pairs); "
      "windows whose beads move > 1 px/frame: median |error| %.3f px over %zu, their "
      "median |truth| %.2f px; %.1f %% of unmasked vectors carry a value\n",
      med, err.size(), med_moving, err_moving.size(), median(truth_moving),
      100.0 * with_value / measured);
  // Measured 0.15 px and 1.3 px (README, PIV): bounds ~60 % above, far below what a broken
  // field gives (a zero field: the moving windows' median |truth|, ~8 px).
  EXPECT_LE(med, 0.25);
  EXPECT_LE(med_moving, 2.0);
  EXPECT_GT(err_moving.size(), 1000u);
  EXPECT_GT(with_value, 0.95 * measured);
}

}  // namespace
}  // namespace gd::piv::test
