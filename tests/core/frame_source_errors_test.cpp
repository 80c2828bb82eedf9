// Bad footage gives an Error that names the file and the frame: unreadable, corrupt,
// truncated, mismatched frame size, empty sequence.
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/frame_source.hpp"
#include "core/synthetic_particles.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

std::vector<cv::Mat> clip(int n, cv::Size size = {64, 48}) {
  gd::ParticleImageParams p;
  p.size = size;
  return gd::make_particle_clip(
      p, [](cv::Point2d) { return cv::Point2d(1, 0); }, n);
}

void write_seq(const fs::path& dir, const std::vector<cv::Mat>& frames) {
  fs::create_directories(dir);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "f_%03zu.png", i);
    cv::imwrite((dir / name).string(), frames[i]);
  }
}

void truncate_file(const fs::path& p, double keep) {
  fs::resize_file(p, static_cast<std::uintmax_t>(fs::file_size(p) * keep));
}

// Reads everything; returns the Error raised (fails the test if none).
gd::Error read_all_expect_error(const std::string& spec) {
  try {
    auto src = gd::open_frames(spec);
    while (src->next()) {
    }
  } catch (const gd::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error reading " << spec;
  return gd::Error("", "");
}

TEST(FrameSourceErrors, MissingInputNamesIt) {
  TempDir tmp;
  const auto e = read_all_expect_error((tmp / "nope.avi").string());
  EXPECT_NE(e.where().find("nope.avi"), std::string::npos);
  EXPECT_NE(e.reason().find("no such file"), std::string::npos);
}

TEST(FrameSourceErrors, EmptySequences) {
  TempDir tmp;
  fs::create_directory(tmp / "empty");
  auto e = read_all_expect_error((tmp / "empty").string());
  EXPECT_NE(e.where().find("empty"), std::string::npos);
  EXPECT_NE(e.reason().find("empty sequence"), std::string::npos);
  e = read_all_expect_error((tmp / "empty/f_%03d.png").string());
  EXPECT_NE(e.reason().find("empty sequence"), std::string::npos);
  e = read_all_expect_error((tmp / "empty/*.png").string());
  EXPECT_NE(e.reason().find("empty sequence"), std::string::npos);
}

TEST(FrameSourceErrors, UnreadableFrameNamesFileAndFrame) {
  TempDir tmp;
  write_seq(tmp / "seq", clip(4));
  std::ofstream(tmp / "seq/f_002.png", std::ios::trunc) << "this is not a PNG";
  const auto e = read_all_expect_error((tmp / "seq").string());
  EXPECT_NE(e.where().find("f_002.png"), std::string::npos) << e.what();
  EXPECT_NE(e.where().find("frame 2"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, TruncatedImageNamesFileAndFrame) {
  TempDir tmp;
  write_seq(tmp / "seq", clip(3));
  truncate_file(tmp / "seq/f_001.png", 0.5);
  const auto e = read_all_expect_error((tmp / "seq").string());
  EXPECT_NE(e.where().find("f_001.png: frame 1"), std::string::npos) << e.what();
}

// Decoders that fill a short file silently (stb's BMP: zeros; libjpeg: grey after a warning)
// must not hand PIV a frame of filler: every truncation of BMPs (grey, colour, odd widths whose
// rows are padded) and JPEGs (baseline, progressive) is an error naming the file and frame,
// and the whole files, also with bytes after a JPEG's end, read as before.
TEST(FrameSourceErrors, TruncatedBmpAndJpegAreErrorsWholeOnesRead) {
  struct Kind {
    std::string ext;
    std::vector<int> params;
    bool colour;
    cv::Size size;
  };
  const std::vector<Kind> kinds{
      {".bmp", {}, false, {64, 48}},
      {".bmp", {}, true, {61, 37}},
      {".bmp", {}, false, {33, 20}},
      {".jpg", {cv::IMWRITE_JPEG_QUALITY, 95}, false, {64, 48}},
      {".jpg", {cv::IMWRITE_JPEG_PROGRESSIVE, 1}, true, {61, 37}},
  };
  for (const auto& k : kinds) {
    SCOPED_TRACE(k.ext + " " + std::to_string(k.size.width) + (k.colour ? " colour" : " grey"));
    TempDir tmp;
    fs::create_directories(tmp / "seq");
    const auto frames = clip(3, k.size);
    for (int i = 0; i < 3; ++i) {
      cv::Mat m = frames[static_cast<std::size_t>(i)];
      if (k.colour) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
      ASSERT_TRUE(
          cv::imwrite((tmp / ("seq/f_00" + std::to_string(i) + k.ext)).string(), m, k.params));
    }
    {
      auto src = gd::open_frames((tmp / "seq").string());
      int n = 0;
      while (src->next()) ++n;
      EXPECT_EQ(n, 3);
    }
    const fs::path f1 = tmp / ("seq/f_001" + k.ext);
    const std::uintmax_t whole = fs::file_size(f1);
    if (k.ext == ".jpg") {
      std::ofstream(f1, std::ios::app) << "trailing bytes after the end of the image";
      auto src = gd::open_frames((tmp / "seq").string());
      int n = 0;
      while (src->next()) ++n;
      EXPECT_EQ(n, 3);
    }
    for (const double keep : {0.3, 0.6, 0.9}) {
      fs::resize_file(f1, static_cast<std::uintmax_t>(static_cast<double>(whole) * keep));
      const auto e = read_all_expect_error((tmp / "seq").string());
      EXPECT_NE(e.where().find("f_001" + k.ext + ": frame 1"), std::string::npos) << e.what();
      EXPECT_NE(e.reason().find("truncated"), std::string::npos) << e.what();
    }
    fs::resize_file(f1, whole - 1);
    EXPECT_NE(read_all_expect_error((tmp / "seq").string()).reason().find("truncated"),
              std::string::npos);
  }
}

TEST(FrameSourceErrors, MismatchedFrameSize) {
  TempDir tmp;
  auto frames = clip(4);
  write_seq(tmp / "seq", frames);
  cv::Mat big(frames[0].rows + 2, frames[0].cols, CV_8UC1, cv::Scalar(3));
  cv::imwrite((tmp / "seq/f_003.png").string(), big);
  const auto e = read_all_expect_error((tmp / "seq").string());
  EXPECT_NE(e.where().find("f_003.png: frame 3"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("differs from the first frame"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, CorruptTiff) {
  TempDir tmp;
  std::ofstream(tmp / "bad.tif") << "II*\0garbage that is not a TIFF directory";
  const auto e = read_all_expect_error((tmp / "bad.tif").string());
  EXPECT_NE(e.where().find("bad.tif"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, TruncatedTiffStack) {
  TempDir tmp;
  {
    auto sink = gd::create_frame_sink(tmp / "s.tif");
    for (const auto& f : clip(6, {128, 96})) sink->write(f);
    sink->commit();
  }
  truncate_file(tmp / "s.tif", 0.6);
  const auto e = read_all_expect_error((tmp / "s.tif").string());
  EXPECT_NE(e.where().find("s.tif"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, TruncatedVideoNamesFileAndFrame) {
  TempDir tmp;
  {
    auto sink = gd::create_frame_sink(tmp / "v.avi", {50.0, "ffv1"});
    for (const auto& f : clip(20, {128, 96})) sink->write(f);
    sink->commit();
  }
  truncate_file(tmp / "v.avi", 0.5);
  const auto e = read_all_expect_error((tmp / "v.avi").string());
  EXPECT_NE(e.where().find("v.avi"), std::string::npos) << e.what();
  EXPECT_NE(e.where().find("frame"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("truncated"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, NotAVideo) {
  TempDir tmp;
  std::ofstream(tmp / "junk.avi") << std::string(5000, 'x');
  const auto e = read_all_expect_error((tmp / "junk.avi").string());
  EXPECT_NE(e.where().find("junk.avi"), std::string::npos) << e.what();
}

TEST(FrameSourceErrors, OutOfRangeIndex) {
  TempDir tmp;
  write_seq(tmp / "seq", clip(3));
  auto src = gd::open_frames((tmp / "seq").string());
  try {
    src->at(3);
    FAIL() << "no error";
  } catch (const gd::Error& e) {
    EXPECT_NE(e.where().find("frame 3"), std::string::npos);
  }
}

}  // namespace
