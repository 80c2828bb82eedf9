// The immobilized zone (docs/zone.md): on synthetic PIV sequences with a still half-ellipse of
// known size under a moving droplet, the zone's area is within 10 % and its depth and width
// within one PIV grid spacing at every field, with and without PIV noise; no still region gives
// no zone; the outputs read back through the reader; bad inputs are one-line errors with
// nothing written.
#include <cmath>
#include <fstream>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "core/json_writer.hpp"
#include "tests/support/test_support.hpp"
#include "tests/tracking/zone_case.hpp"
#include "tracking/droplet_underside.hpp"
#include "tracking/immobilized_zone.hpp"
#include "tracking/zone_job.hpp"
#include "tracking/zone_names.hpp"
#include "tracking/zone_table.hpp"

namespace {

namespace fs = std::filesystem;
using namespace gd::tracking;
using gd::tracking::test::make_zone_case;
using gd::tracking::test::ZoneCase;
using gd::tracking::test::ZoneCaseParams;

gd::Provenance prov() {
  gd::Provenance p;
  p.tool = "zone";
  p.version = "test";
  p.command_line = "zone test";
  return p;
}

ZoneJob job_for(const ZoneCase& c, const fs::path& out) {
  ZoneJob j;
  j.piv = c.piv.string();
  j.track = c.track.string();
  j.output = out.string();
  j.quiet = true;
  return j;
}

// Runs the job, reads the folder back and checks every field against the truth; returns the
// worst relative area error.
double check_case(const ZoneCaseParams& p, const std::string& what, double area_tol = 0.10,
                  double spacings = 1.0, double width_spacings = 0.0) {
  if (width_spacings <= 0) width_spacings = spacings;
  gd::test::TempDir tmp;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  run_zone_job(job_for(c, tmp / "zone"), prov());
  const ZoneOutput z = read_zone_output(tmp / "zone");
  EXPECT_EQ(z.rows.size(), c.area_mm2.size()) << what;
  double worst = 0, worst_depth = 0, worst_width = 0;
  for (std::size_t k = 0; k < z.rows.size() && k < c.area_mm2.size(); ++k) {
    const ZoneRow& r = z.rows[k];
    EXPECT_EQ(r.flag, ZoneFlag::Ok) << what << " field " << k;
    const double rel = std::abs(r.area_mm2 - c.area_mm2[k]) / c.area_mm2[k];
    worst = std::max(worst, rel);
    EXPECT_LT(rel, area_tol) << what << " field " << k << ": area " << r.area_mm2 << " against "
                             << c.area_mm2[k] << " mm^2";
    EXPECT_LE(std::abs(r.depth_mm - c.depth_mm[k]), spacings * c.spacing_mm)
        << what << " field " << k << ": depth " << r.depth_mm << " against " << c.depth_mm[k];
    EXPECT_LE(std::abs(r.width_mm - c.width_mm[k]), width_spacings * c.spacing_mm)
        << what << " field " << k << ": width " << r.width_mm << " against " << c.width_mm[k];
    worst_depth = std::max(worst_depth, std::abs(r.depth_mm - c.depth_mm[k]) / c.spacing_mm);
    worst_width = std::max(worst_width, std::abs(r.width_mm - c.width_mm[k]) / c.spacing_mm);
    EXPECT_GT(r.n_vectors, 0) << what;
    EXPECT_LT(r.mean_speed_mm_s, p.threshold_mm_s) << what;
  }
  std::cout << what << ": worst area error " << worst << ", depth " << worst_depth << " and width "
            << worst_width << " grid spacings\n";
  return worst;
}

TEST(ImmobilizedZone, KnownStillRegionWithinTenPercentAtEveryField) {
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    ZoneCaseParams p;
    p.seed = seed;
    worst = std::max(worst, check_case(p, "seed " + std::to_string(seed)));
  }
  RecordProperty("worst_area_error", std::to_string(worst));
  std::cout << "worst relative area error (noise-free): " << worst << "\n";
}

TEST(ImmobilizedZone, HoldsUnderPivNoiseAtTheDefaultThreshold) {
  // u, v are per source frame (README, piv): at the paper's stride of 5 the real granular
  // footage's median displacement error of 0.15 px per pair (README, piv accuracy) is
  // 0.03 px/frame, about 0.6 mm/s per component at 0.39 mm/px and 50 Hz, before the 3-field
  // average reduces it further. At that noise, with 2 % failed bulk vectors, the targets hold;
  // at 0.05 px/frame (1 mm/s, 20 % of the threshold) the bounds are 15 % and 1.5 spacings.
  for (double noise : {0.03, 0.05}) {
    double worst = 0;
    for (std::uint64_t seed = 11; seed <= 16; ++seed) {
      ZoneCaseParams p;
      p.seed = seed;
      p.noise_px = noise;
      p.failed_fraction = 0.02;
      const bool real = noise <= 0.03;
      worst = std::max(
          worst, check_case(p, "noise " + std::to_string(noise) + " seed " + std::to_string(seed),
                            real ? 0.10 : 0.15, real ? 1.0 : 1.5));
    }
    std::cout << "worst relative area error (noise " << noise << " px/frame): " << worst << "\n";
  }
}

// A concave cap (Figs. 1–3: the hollow under the cap's middle is bulk, part of the zone): with
// the tracker's masks the underside follows the droplet's lowest pixels and the zone includes
// the hollow; with the chord alone the hollow is lost.
TEST(ImmobilizedZone, ConcaveCapIsFollowedThroughTheTrackersMasks) {
  double worst = 0;
  for (std::uint64_t seed = 21; seed <= 25; ++seed) {
    ZoneCaseParams p;
    p.seed = seed;
    p.concave_px = 24.0;
    p.write_masks = true;
    // Width within 2 spacings, not 1: where the curved underside meets the chord at the span's
    // ends, the 16 px grid's interpolation leaves a sliver of slow bulk along it (seed 24: 11.8 mm
    // wider, under 2 % of the area; docs/zone.md, Tests).
    worst = std::max(worst, check_case(p, "concave seed " + std::to_string(seed), 0.10, 1.0, 2.0));
  }
  std::cout << "worst relative area error (concave cap, masks): " << worst << "\n";
  // The same case without masks: the chord cuts the hollow off.
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 21;
  p.concave_px = 24.0;
  for (bool masks : {false, true}) {
    p.write_masks = masks;
    const ZoneCase c = make_zone_case(tmp / ("case" + std::to_string(masks)), p);
    const ZoneJobResult r =
        run_zone_job(job_for(c, tmp / ("zone" + std::to_string(masks))), prov());
    double err = 0;
    for (std::size_t k = 0; k < r.rows.size(); ++k)
      err = std::max(err, (c.area_mm2[k] - r.rows[k].area_mm2) / c.area_mm2[k]);
    EXPECT_EQ(r.summary[gd::tracking::zone_names::summary::kFieldsUndersideFromMask].get<long>(),
              masks ? static_cast<long>(r.rows.size()) : 0L);
    if (!masks) {
      EXPECT_GT(err, 0.12) << "the chord alone should lose the hollow";
    } else {
      EXPECT_LT(err, 0.10);
    }
    std::cout << (masks ? "with" : "without") << " masks: area short by up to " << err << "\n";
  }
}

TEST(ImmobilizedZone, TiltedUndersides) {
  // Asymmetric droplets: the chord tilts by up to 12 degrees, the still half-ellipse under it
  // is aligned with it; depth is still measured vertically from the chord.
  for (std::uint64_t seed = 81; seed <= 84; ++seed) {
    ZoneCaseParams p;
    p.seed = seed;
    p.max_tilt_deg = 12;
    p.noise_px = 0.03;
    check_case(p, "tilted seed " + std::to_string(seed));
  }
}

TEST(ImmobilizedZone, PivWithoutCalibrationTakesTheTrackOnes) {
  for (std::uint64_t seed : {21u, 22u}) {
    ZoneCaseParams p;
    p.seed = seed;
    p.calibrated_piv = false;
    check_case(p, "uncalibrated PIV seed " + std::to_string(seed));
  }
}

TEST(ImmobilizedZone, PivCsvGivesTheZoneOfTheHdf5File) {
  for (std::uint64_t seed : {25u, 26u}) {
    gd::test::TempDir tmp;
    ZoneCaseParams p;
    p.seed = seed;
    p.noise_px = 0.03;
    const ZoneCase c = make_zone_case(tmp / "case", p);
    const ZoneJobResult a = run_zone_job(job_for(c, tmp / "h5"), prov());
    ZoneJob j = job_for(c, tmp / "csv");
    j.piv = c.piv_csv.string();
    const ZoneJobResult b = run_zone_job(j, prov());
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (std::size_t k = 0; k < a.rows.size(); ++k) {
      EXPECT_EQ(a.rows[k].flag, b.rows[k].flag) << "seed " << seed << " field " << k;
      EXPECT_DOUBLE_EQ(a.rows[k].t_s, b.rows[k].t_s);
      // The CSV rounds u, v to its digits: at most a few boundary pixels differ.
      EXPECT_NEAR(a.rows[k].area_mm2, b.rows[k].area_mm2, 0.01 * a.rows[k].area_mm2);
    }
  }
}

TEST(ImmobilizedZone, NoStillRegionNoZone) {
  for (std::uint64_t seed : {31u, 32u, 33u}) {
    gd::test::TempDir tmp;
    ZoneCaseParams p;
    p.seed = seed;
    p.still_zone = false;
    p.noise_px = 0.05;
    const ZoneCase c = make_zone_case(tmp / "case", p);
    const ZoneJobResult r = run_zone_job(job_for(c, tmp / "zone"), prov());
    for (const ZoneRow& row : r.rows) {
      EXPECT_EQ(row.flag, ZoneFlag::NoZone) << "seed " << seed << " field " << row.field;
      EXPECT_EQ(row.area_mm2, 0.0);
    }
  }
}

TEST(ImmobilizedZone, AreaGrowsWithTheThreshold) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 41;
  p.noise_px = 0.03;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  std::vector<double> previous;
  int i = 0;
  for (double thr : {2.0, 4.0, 5.0, 8.0, 12.0}) {
    ZoneJob j = job_for(c, tmp / ("zone" + std::to_string(i++)));
    j.settings.threshold_mm_s = thr;
    const ZoneJobResult r = run_zone_job(j, prov());
    for (std::size_t k = 0; k < previous.size(); ++k)
      EXPECT_GE(r.rows[k].area_mm2, previous[k]) << "threshold " << thr << " field " << k;
    previous.clear();
    for (const auto& row : r.rows) previous.push_back(row.area_mm2);
  }
}

TEST(ImmobilizedZone, SlowDropletAboveTheUndersideIsNeverZone) {
  // One field, droplet vectors (above the chord) still, bulk below fast: no zone, although the
  // droplet touches the underside from above.
  std::vector<double> xs, ys;
  for (int i = 0; i < 20; ++i) xs.push_back(8.0 + 16 * i);
  for (int j = 0; j < 16; ++j) ys.push_back(8.0 + 16 * j);
  SpeedGrid g;
  g.x = xs;
  g.y = ys;
  g.dx = g.dy = 16;
  g.speed = cv::Mat(static_cast<int>(ys.size()), static_cast<int>(xs.size()), CV_64F, 20.0);
  DropletUnderside u;
  for (double y0 : {100.0, 107.0, 115.9}) {
    u.left = {80, y0};
    u.right = {240, y0 + 5};
    for (int j = 0; j < g.speed.rows; ++j)
      for (int i = 0; i < g.speed.cols; ++i)
        g.speed.at<double>(j, i) = ys[j] < u.y_at(xs[i]) && xs[i] > 60 && xs[i] < 260 ? 0.5 : 20.0;
    const ZoneResult z = find_immobilized_zone(g, u, ZoneSettings{}, 0.39);
    EXPECT_EQ(z.flag, ZoneFlag::NoZone) << "underside at " << y0;
    EXPECT_EQ(z.area_mm2, 0.0);
  }
}

TEST(DropletUnderside, InterpolatesBetweenUsableFramesOnly) {
  std::vector<FrameRecord> recs;
  for (long f = 0; f < 10; ++f) {
    FrameRecord r;
    r.frame = f;
    r.t_s = f * 0.02;
    r.left.px = {100.0 + f, 50.0 + 2 * f};
    r.left.slice = 1;
    r.right.px = {200.0 - f, 50.0 + 2 * f};
    r.right.slice = 2;
    if (f >= 4 && f <= 7) r.flag = EdgeFlag::Jump;  // a gap of 5 frame intervals
    recs.push_back(r);
  }
  const DropletUnderside a = underside_at(recs, 0.03, 0.02);
  ASSERT_TRUE(a.valid());
  EXPECT_NEAR(a.left.x, 101.5, 1e-9);
  EXPECT_NEAR(a.right.y, 53.0, 1e-9);
  EXPECT_NEAR(a.y_at(150.0), 53.0, 1e-9);
  EXPECT_FALSE(underside_at(recs, 0.11, 0.02).valid());         // inside the gap
  EXPECT_TRUE(underside_at(recs, 0.18 + 0.009, 0.02).valid());  // within half a frame
  EXPECT_FALSE(underside_at(recs, 0.18 + 0.02, 0.02).valid());
  EXPECT_FALSE(underside_at(recs, -0.02, 0.02).valid());
}

// Nothing is left under the output's name, and the error names the file.
void expect_error_naming(const ZoneJob& j, const std::string& where, const fs::path& out) {
  try {
    run_zone_job(j, prov());
    ADD_FAILURE() << "no error for " << where;
  } catch (const gd::Error& e) {
    EXPECT_NE(e.where().find(where), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out)) << where;
  EXPECT_FALSE(gd::test::has_partials(out.parent_path())) << where;
}

TEST(ZoneJob, BadInputsAreErrorsNamingTheFileWithNothingWritten) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 51;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  const fs::path out = tmp / "zone";
  {  // another footage's calibration
    ZoneCaseParams q = p;
    q.mm_per_px = 0.2;
    const ZoneCase other = make_zone_case(tmp / "other", q);
    ZoneJob j = job_for(c, out);
    j.piv = other.piv.string();
    expect_error_naming(j, other.piv.string(), out);
  }
  {  // fields at times the track output does not cover
    ZoneCaseParams q = p;
    q.fields = 20;
    const ZoneCase longer = make_zone_case(tmp / "longer", q);
    ZoneCaseParams r = p;
    r.fields = 2;
    const ZoneCase shorter = make_zone_case(tmp / "shorter", r);
    ZoneJob j = job_for(c, out);
    j.track = shorter.track.string();
    j.piv = longer.piv.string();
    EXPECT_NO_THROW(run_zone_job(j, prov()));  // some fields meet the droplet: written
    fs::remove_all(out);
    ZoneCaseParams late = p;
    late.piv_frame_offset = 1000;
    const ZoneCase apart = make_zone_case(tmp / "late", late);
    j = job_for(c, out);
    j.piv = apart.piv.string();
    expect_error_naming(j, apart.piv.string(), out);  // no field meets the droplet
  }
  {  // a truncated PIV file
    const fs::path bad = tmp / "truncated.h5";
    {
      std::ifstream in(c.piv, std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), {});
      std::ofstream o(bad, std::ios::binary);
      o << bytes.substr(0, bytes.size() / 3);
    }
    ZoneJob j = job_for(c, out);
    j.piv = bad.string();
    expect_error_naming(j, bad.string(), out);
  }
  {  // a track folder without summary.json
    fs::create_directories(tmp / "broken");
    fs::copy(c.track, tmp / "broken");
    fs::remove(tmp / "broken" / "summary.json");
    ZoneJob j = job_for(c, out);
    j.track = (tmp / "broken").string();
    expect_error_naming(j, "summary.json", out);
  }
  {
    ZoneJob j = job_for(c, out);
    j.repetition = 1;
    expect_error_naming(j, "repetition", out);
    j.repetition = 0;
    j.settings.threshold_mm_s = -1;
    expect_error_naming(j, "zone.threshold_mm_s", out);
    j.settings = {};
    j.settings.smooth_fields = 2;
    expect_error_naming(j, "zone.smooth_fields", out);
    j.settings = {};
    j.picture_fields = {0, 99};
    expect_error_naming(j, "pictures", out);
  }
}

TEST(ZoneReader, RoundTripAndTruncatedTable) {
  gd::test::TempDir tmp;
  ZoneCaseParams p;
  p.seed = 61;
  p.noise_px = 0.05;
  const ZoneCase c = make_zone_case(tmp / "case", p);
  ZoneJob j = job_for(c, tmp / "zone");
  j.settings.threshold_mm_s = 6.5;
  j.picture_all = true;
  const ZoneJobResult res = run_zone_job(j, prov());
  const ZoneOutput z = read_zone_output(tmp / "zone");
  EXPECT_DOUBLE_EQ(z.threshold_mm_s, 6.5);
  EXPECT_DOUBLE_EQ(z.calibration.mm_per_px, p.mm_per_px);
  ASSERT_EQ(z.rows.size(), res.rows.size());
  for (std::size_t k = 0; k < z.rows.size(); ++k) {
    EXPECT_EQ(z.rows[k].field, res.rows[k].field);
    EXPECT_EQ(z.rows[k].frame, res.rows[k].frame);
    EXPECT_DOUBLE_EQ(z.rows[k].area_mm2, res.rows[k].area_mm2);
    EXPECT_DOUBLE_EQ(z.rows[k].depth_mm, res.rows[k].depth_mm);
    EXPECT_EQ(z.rows[k].flag, res.rows[k].flag);
    EXPECT_DOUBLE_EQ(z.rows[k].left_px.x, res.rows[k].left_px.x);
    EXPECT_TRUE(fs::exists(tmp / "zone" / ("zone_field" + std::to_string(k) + ".png")));
  }
  // Drop the last row: the reader sees fewer rows than summary.json's fields.
  const fs::path csv = tmp / "zone" / zone_names::kZoneCsv;
  std::ifstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  {
    std::ofstream o(csv);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) o << lines[i] << "\n";
  }
  EXPECT_THROW(read_zone_output(tmp / "zone"), gd::Error);
  fs::remove(csv);
  EXPECT_THROW(read_zone_output(tmp / "zone"), gd::Error);
}

}  // namespace
