// Every FrameSource kind reads a generated clip back frame-identical (lossless containers) or
// within a stated tolerance (MJPG).
#include <tiffio.h>

#include <memory>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

#include "core/frame_sink_factory.hpp"
#include "core/frame_source.hpp"
#include "core/synthetic_particles.hpp"
#include "tests/support/test_support.hpp"

namespace {

using gd::test::TempDir;

std::vector<cv::Mat> clip(int depth, int n = 6, cv::Size size = {96, 64}) {
  gd::ParticleImageParams p;
  p.size = size;
  p.depth = depth;
  p.seed = 7;
  return gd::make_particle_clip(
      p, [](cv::Point2d) { return cv::Point2d(1.3, -0.7); }, n);
}

void write_all(const std::filesystem::path& out, const std::vector<cv::Mat>& frames,
               gd::FrameSinkOptions opt = {}) {
  auto sink = gd::create_frame_sink(out, opt);
  for (const auto& f : frames) sink->write(f);
  sink->commit();
}

double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  double m = 0;
  cv::minMaxLoc(cv::abs(a - b), nullptr, &m);
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::minMaxLoc(d, nullptr, &m);
  return m;
}

void expect_identical(gd::FrameSource& src, const std::vector<cv::Mat>& frames) {
  long n = 0;
  while (auto f = src.next()) {
    ASSERT_LT(n, static_cast<long>(frames.size()));
    EXPECT_EQ(f->index, n);
    EXPECT_EQ(f->image.type(), frames[n].type());
    EXPECT_EQ(max_abs_diff(f->image, frames[n]), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, static_cast<long>(frames.size()));
}

TEST(FrameSource, PngSequenceFolderIsIdentical8And16Bit) {
  for (int depth : {CV_8U, CV_16U}) {
    TempDir tmp;
    const auto frames = clip(depth);
    write_all(tmp / "seq", frames);
    auto src = gd::open_frames((tmp / "seq").string(), {25.0});
    EXPECT_EQ(src->size(), 6);
    EXPECT_EQ(src->depth(), depth);
    EXPECT_EQ(src->frame_size(), cv::Size(96, 64));
    expect_identical(*src, frames);
  }
}

TEST(FrameSource, PrintfPatternAndGlobSelectTheSameSequence) {
  TempDir tmp;
  const auto frames = clip(CV_8U);
  write_all(tmp / "seq", frames);
  auto a = gd::open_frames((tmp / "seq/frame_%05d.png").string());
  auto b = gd::open_frames((tmp / "seq/frame_*.png").string());
  expect_identical(*a, frames);
  expect_identical(*b, frames);
}

// Issue 9, defect 9: a printf pattern's numbers are the frames' indices, so a missing file
// leaves a gap in index and time; a sequence starting at 1000 still starts at index 0.
TEST(FrameSource, PrintfPatternNumbersAreTheIndicesGapsIncluded) {
  TempDir tmp;
  const auto frames = clip(CV_8U, 3, {32, 24});
  std::filesystem::create_directory(tmp / "gap");
  const long numbers[] = {1000, 1001, 1003};
  for (std::size_t k = 0; k < 3; ++k)
    cv::imwrite((tmp / "gap" / ("img" + std::to_string(numbers[k]) + ".png")).string(), frames[k]);
  for (const double fps : {0.0, 50.0}) {
    auto src = gd::open_frames((tmp / "gap/img%d.png").string(), {fps});
    std::vector<long> idx;
    std::vector<double> t;
    while (auto f = src->next()) idx.push_back(f->index), t.push_back(f->time_s);
    EXPECT_EQ(idx, (std::vector<long>{0, 1, 3}));
    if (fps > 0) {
      EXPECT_EQ(t, (std::vector<double>{0.0, 1 / 50.0, 3 / 50.0}));
    }
    EXPECT_EQ(src->at(2).index, 3);  // at() takes the position in the list
  }
  // A folder or a glob has no numbering to go by: positions, as before.
  auto folder = gd::open_frames((tmp / "gap").string());
  folder->next();
  folder->next();
  EXPECT_EQ(folder->next()->index, 2);
}

TEST(FrameSource, NaturalSortOrdersNumbersByValue) {
  TempDir tmp;
  const auto frames = clip(CV_8U, 12);
  // Unpadded names: lexical order would put img10 before img2.
  for (int i = 0; i < 12; ++i)
    cv::imwrite((tmp / ("img" + std::to_string(i) + ".png")).string(), frames[i]);
  auto src = gd::open_frames(tmp.path().string());
  expect_identical(*src, frames);
  EXPECT_TRUE(gd::natural_less("a2.png", "a10.png"));
  EXPECT_FALSE(gd::natural_less("a10.png", "a2.png"));
  EXPECT_TRUE(gd::natural_less("run1_f9", "run2_f1"));
}

TEST(FrameSource, TiffStackIsIdentical8And16Bit) {
  for (int depth : {CV_8U, CV_16U}) {
    TempDir tmp;
    const auto frames = clip(depth);
    write_all(tmp / "stack.tif", frames);
    auto src = gd::open_frames((tmp / "stack.tif").string());
    EXPECT_EQ(src->size(), 6);
    EXPECT_TRUE(src->random_access());
    expect_identical(*src, frames);
    EXPECT_EQ(max_abs_diff(src->at(4).image, frames[4]), 0.0);
  }
}

// Our TIFF stacks are deflate-compressed, which every common reader has built in, and a second
// library (Python's tifffile, Debian's python3-tifffile; skipped without it) reads the same
// pixels, page by page, 8 and 16 bit.
TEST(FrameSource, TiffStacksAreDeflateAndASecondLibraryReadsTheSamePixels) {
  const bool tifffile =
      gd::test::run_command("/usr/bin/python3 -c 'import tifffile' 2>/dev/null").exit_code == 0;
  for (int depth : {CV_8U, CV_16U}) {
    TempDir tmp;
    const auto frames = clip(depth);
    write_all(tmp / "stack.tif", frames);
    std::unique_ptr<TIFF, void (*)(TIFF*)> t(TIFFOpen((tmp / "stack.tif").c_str(), "r"), TIFFClose);
    ASSERT_TRUE(t);
    std::uint16_t compression = 0;
    ASSERT_EQ(TIFFGetField(t.get(), TIFFTAG_COMPRESSION, &compression), 1);
    EXPECT_EQ(compression, COMPRESSION_ADOBE_DEFLATE);
    if (!tifffile) continue;
    const auto r = gd::test::run_command(
        "/usr/bin/python3 -c 'import sys, numpy, tifffile\n"
        "for p in tifffile.TiffFile(sys.argv[1]).pages:\n"
        "    a = p.asarray()\n"
        "    w = numpy.arange(a.size, dtype=numpy.int64) % 9973 + 1\n"
        "    print(a.shape[1], a.shape[0], a.dtype.itemsize, int((a.ravel().astype(numpy.int64) "
        "* w).sum()))' " +
        (tmp / "stack.tif").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream lines(r.out);
    for (const auto& f : frames) {
      long w = 0, h = 0, bytes = 0;
      long long weighted = 0;
      ASSERT_TRUE(lines >> w >> h >> bytes >> weighted) << r.out;
      EXPECT_EQ(w, f.cols);
      EXPECT_EQ(h, f.rows);
      EXPECT_EQ(bytes, depth == CV_16U ? 2 : 1);
      // Every pixel weighted by its place (row-major), so a permutation shows too.
      cv::Mat v;
      f.convertTo(v, CV_64F);
      long long expect = 0;
      for (int i = 0; i < static_cast<int>(v.total()); ++i)
        expect += static_cast<long long>(v.at<double>(i / v.cols, i % v.cols)) * (i % 9973 + 1);
      EXPECT_EQ(weighted, expect);
    }
  }
  if (!tifffile)
    GTEST_SKIP() << "no tifffile for /usr/bin/python3 (python3-tifffile): deflate "
                    "checked, the second reader not";
}

TEST(FrameSource, Ffv1VideoIsIdenticalWithTimesAndRandomAccess) {
  TempDir tmp;
  const auto frames = clip(CV_8U, 8);
  write_all(tmp / "clip.avi", frames, {50.0, "ffv1"});
  auto src = gd::open_frames((tmp / "clip.avi").string());
  EXPECT_EQ(src->size(), 8);
  EXPECT_DOUBLE_EQ(src->fps(), 50.0);
  expect_identical(*src, frames);
  ASSERT_TRUE(src->random_access());
  const gd::Frame f5 = src->at(5);
  EXPECT_EQ(f5.index, 5);
  EXPECT_NEAR(f5.time_s, 0.1, 1e-12);
  EXPECT_EQ(max_abs_diff(f5.image, frames[5]), 0.0);
  EXPECT_EQ(max_abs_diff(src->at(2).image, frames[2]), 0.0);  // seeking backwards
}

TEST(FrameSource, MjpgVideoWithinStatedTolerance) {
  // MJPG is lossy: at quality 95, a mean absolute error under 1.5 counts and a 99th-percentile
  // error under 12 counts on sharp 2.5 px particles (measured ~0.7 and ~6).
  TempDir tmp;
  const auto frames = clip(CV_8U, 5, {128, 96});
  write_all(tmp / "clip.avi", frames, {50.0, "mjpg", 95});
  auto src = gd::open_frames((tmp / "clip.avi").string());
  long n = 0;
  while (auto f = src->next()) {
    cv::Mat d;
    cv::absdiff(f->image, frames[n], d);
    EXPECT_LT(cv::mean(d)[0], 1.5) << "frame " << n;
    std::vector<uchar> v(d.begin<uchar>(), d.end<uchar>());
    std::nth_element(v.begin(), v.begin() + v.size() * 99 / 100, v.end());
    EXPECT_LE(v[v.size() * 99 / 100], 12) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 5);
}

// H.264 (the overlays' codec for .mp4: it plays in browsers): every frame lands, an odd size is
// padded to the next even one by repeating the last row and column, and each decoded frame is
// much closer to its own original than to the next one (x264 at OpenCV's default rate is lossy:
// a mean error of 4-5 counts on these sharp particle images, mp4v's is under 4).
TEST(FrameSource, H264IsPaddedToEvenSizesAndKeepsEveryFrame) {
  for (const cv::Size size : {cv::Size(128, 96), cv::Size(65, 47)}) {
    TempDir tmp;
    const auto frames = clip(CV_8U, 6, size);
    write_all(tmp / "clip.mp4", frames, {50.0, "h264"});
    const auto probe = gd::test::run_command(
        "ffprobe -v error -select_streams v:0 -show_entries stream=codec_name -of csv=p=0 " +
        (tmp / "clip.mp4").string());
    EXPECT_EQ(probe.out, "h264\n") << probe.err;
    auto src = gd::open_frames((tmp / "clip.mp4").string());
    long n = 0;
    while (auto f = src->next()) {
      ASSERT_EQ(f->image.cols, size.width + size.width % 2);
      ASSERT_EQ(f->image.rows, size.height + size.height % 2);
      const cv::Mat got = f->image(cv::Rect({0, 0}, size));
      const auto k = static_cast<std::size_t>(n);
      const double own = cv::norm(got, frames[k], cv::NORM_L1);
      const double other = cv::norm(got, frames[(k + 1) % frames.size()], cv::NORM_L1);
      EXPECT_LT(own, 0.5 * other) << "frame " << n;
      ++n;
    }
    EXPECT_EQ(n, 6);
  }
}

TEST(FrameSource, ColourImagesBecomeGrey) {
  TempDir tmp;
  cv::Mat bgr(20, 30, CV_8UC3, cv::Scalar(10, 100, 200));
  cv::imwrite((tmp / "c.png").string(), bgr);
  auto src = gd::open_frames((tmp / "c.png").string());
  const auto f = src->next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.type(), CV_8UC1);
  // ITU-R 601 luma: 0.299 R + 0.587 G + 0.114 B.
  EXPECT_NEAR(f->image.at<uchar>(3, 3), 0.299 * 200 + 0.587 * 100 + 0.114 * 10, 1.0);
}

TEST(FrameSource, ExplicitListReadsAsOneSequence) {
  TempDir tmp;
  const auto frames = clip(CV_8U, 2);
  cv::imwrite((tmp / "B.png").string(), frames[1]);
  cv::imwrite((tmp / "A.png").string(), frames[0]);
  auto src =
      gd::open_frames(std::vector<std::string>{(tmp / "A.png").string(), (tmp / "B.png").string()});
  expect_identical(*src, frames);  // given order, not sorted
}

TEST(FrameSource, RandomAccessMatchesSequentialForEveryKind) {
  TempDir tmp;
  const auto frames = clip(CV_8U, 7);
  write_all(tmp / "seq", frames);
  write_all(tmp / "s.tif", frames);
  write_all(tmp / "v.mkv", frames, {30.0, "ffv1"});
  for (const char* name : {"seq", "s.tif", "v.mkv"}) {
    auto src = gd::open_frames((tmp / name).string());
    for (long i : {6L, 0L, 3L})
      EXPECT_EQ(max_abs_diff(src->at(i).image, frames[i]), 0.0) << name << " " << i;
  }
}

}  // namespace

namespace {

TEST(FrameSink, ColourOverlaysGoToVideoAndPng) {
  gd::test::TempDir tmp;
  cv::Mat bgr(48, 64, CV_8UC3);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
  for (const char* name : {"c.avi", "cseq"}) {
    auto sink = gd::create_frame_sink(tmp / name, {25.0, ""});
    sink->write(bgr);
    sink->write(bgr);
    EXPECT_THROW(sink->write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(0))), gd::Error) << name;
    sink->commit();
    auto src = gd::open_frames((tmp / name).string());
    const auto f = src->next();
    ASSERT_TRUE(f);
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::Mat d;
    cv::absdiff(f->image, grey, d);
    double mx = 0;
    cv::minMaxLoc(d, nullptr, &mx);
    EXPECT_LE(mx, 1.0) << name;  // lossless colour, read back as grey (rounding only)
  }
}

}  // namespace
