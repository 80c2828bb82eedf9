// core/image_file: PNG through libpng, TIFF through libtiff and BMP/PNM through stb_image
// decode every layout the same as OpenCV does, the rest goes through the codec plugin, broken
// files are reported with a reason, libpng's warnings stay off stderr, and the tools no longer
// load OpenCV's imgcodecs at start-up.
#include "core/image_file.hpp"

#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_sink.hpp"
#include "core/frame_source.hpp"
#include "core/png_codec.hpp"
#include "core/tiff_file.hpp"
#include "tests/support/test_support.hpp"

namespace {

cv::Mat random_image(int type, cv::Size size, unsigned seed) {
  cv::Mat m(size, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  return cv::norm(a, b, cv::NORM_INF);
}

// Grey and colour, 8 and 16 bit, with alpha, odd sizes, two compression levels: the same pixels as
// OpenCV's own PNG decoder (alpha dropped as IMREAD_ANYCOLOR drops it).
TEST(ImageFile, PngMatchesOpenCvForEveryLayout) {
  gd::test::TempDir tmp;
  const int types[] = {CV_8UC1, CV_16UC1, CV_8UC3, CV_16UC3, CV_8UC4};
  const cv::Size sizes[] = {{1, 1}, {17, 5}, {64, 48}};
  unsigned seed = 11;
  for (int type : types)
    for (cv::Size size : sizes)
      for (int level : {1, 9}) {
        const cv::Mat img = random_image(type, size, seed++);
        const auto f = (tmp / std::to_string(seed)).string() + ".png";
        ASSERT_TRUE(cv::imwrite(f, img, {cv::IMWRITE_PNG_COMPRESSION, level}));
        const gd::ImageRead r = gd::read_image(f);
        ASSERT_FALSE(r.image.empty()) << f << ": " << r.error;
        const cv::Mat ref = cv::imread(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
        EXPECT_EQ(max_difference(r.image, ref), 0.0)
            << "type " << type << " size " << size << " channels " << r.image.channels();
      }
}

TEST(ImageFile, BrokenPngSaysWhy) {
  gd::test::TempDir tmp;
  const auto f = tmp / "a.png";
  ASSERT_TRUE(cv::imwrite(f.string(), random_image(CV_8UC1, {64, 64}, 3)));
  const std::string bytes = read_file(f);
  for (std::size_t cut : {std::size_t{20}, bytes.size() / 2}) {
    const auto g = tmp / ("cut" + std::to_string(cut) + ".png");
    std::ofstream(g, std::ios::binary) << bytes.substr(0, cut);
    const gd::ImageRead r = gd::read_image(g.string());
    EXPECT_TRUE(r.image.empty());
    EXPECT_NE(r.error.find("truncated"), std::string::npos) << r.error;
  }
  // A corrupt IDAT (its CRC broken) is an error with libpng's reason.
  std::string bad = bytes;
  const auto idat = bad.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bad[idat + 8] = static_cast<char>(bad[idat + 8] ^ 0x55);
  std::ofstream(tmp / "crc.png", std::ios::binary) << bad;
  const gd::ImageRead r = gd::read_image((tmp / "crc.png").string());
  EXPECT_TRUE(r.image.empty());
  EXPECT_FALSE(r.error.empty());
}

// A PNG whose ancillary text chunk has a bad CRC decodes (libpng only warns): the tools read it
// and print nothing of libpng's.
TEST(ImageFile, LibpngWarningsStayOffStderr) {
  gd::test::TempDir tmp;
  const auto f = tmp / "a.png";
  ASSERT_TRUE(cv::imwrite(f.string(), random_image(CV_8UC1, {32, 32}, 5)));
  std::string bytes = read_file(f);
  // Insert a tEXt chunk with a wrong CRC right after IHDR (8-byte signature + 25-byte IHDR).
  const std::string text = std::string("\0\0\0\x0btEXtComment\0hi", 19) + "\xde\xad\xbe\xef";
  bytes = bytes.substr(0, 33) + text + bytes.substr(33);
  std::ofstream(tmp / "warn.png", std::ios::binary) << bytes;
  const gd::ImageRead r = gd::read_image((tmp / "warn.png").string());
  ASSERT_FALSE(r.image.empty()) << r.error;
  const auto p =
      gd::test::run_command(gd::test::tool("frames").string() + " " + (tmp / "warn.png").string());
  EXPECT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(p.err.find("libpng"), std::string::npos) << p.err;
}

// What every tool reads: the image as one grey channel, as make_frame and read_grey_image give it.
cv::Mat grey_of(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat g;
  cv::cvtColor(m, g, m.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

// BMP (8-bit grey palette, 24-bit colour) and binary PGM/PPM (8 and 16 bit) through stb_image:
// the same grey pixels as OpenCV's decoders; colour stays colour.
TEST(ImageFile, BmpAndPnmMatchOpenCv) {
  gd::test::TempDir tmp;
  struct Case {
    const char* ext;
    int type;
  };
  const Case cases[] = {{".bmp", CV_8UC1},  {".bmp", CV_8UC3}, {".pgm", CV_8UC1},
                        {".pgm", CV_16UC1}, {".ppm", CV_8UC3}, {".ppm", CV_16UC3}};
  unsigned seed = 41;
  for (const Case& c : cases)
    for (cv::Size size : {cv::Size{1, 1}, cv::Size{17, 5}, cv::Size{64, 48}}) {
      const cv::Mat img = random_image(c.type, size, seed++);
      const auto f = (tmp / std::to_string(seed)).string() + c.ext;
      ASSERT_TRUE(cv::imwrite(f, img)) << f;
      const gd::ImageRead r = gd::read_image(f);
      ASSERT_FALSE(r.image.empty()) << f << ": " << r.error;
      const cv::Mat ref = cv::imread(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
      EXPECT_EQ(r.image.depth(), ref.depth()) << f;
      EXPECT_EQ(r.image.channels(), ref.channels()) << f;
      EXPECT_EQ(max_difference(grey_of(r.image), grey_of(ref)), 0.0) << f;
      EXPECT_EQ(max_difference(gd::read_grey_image(f, "test"), grey_of(ref)), 0.0) << f;
    }
}

// TIFF pages through libtiff: grey and colour, 8 and 16 bit, as OpenCV's decoder gives them; a
// float page (a layout left to the plugin) still reads, through imgcodecs.
TEST(ImageFile, TiffMatchesOpenCvAndRareLayoutsGoThroughThePlugin) {
  gd::test::TempDir tmp;
  unsigned seed = 71;
  for (int type : {CV_8UC1, CV_16UC1, CV_8UC3, CV_16UC3, CV_8UC4})
    for (cv::Size size : {cv::Size{1, 1}, cv::Size{17, 5}, cv::Size{64, 48}}) {
      const cv::Mat img = random_image(type, size, seed++);
      const auto f = (tmp / std::to_string(seed)).string() + ".tif";
      ASSERT_TRUE(cv::imwrite(f, img));
      const gd::ImageRead r = gd::read_image(f);
      ASSERT_FALSE(r.image.empty()) << f << ": " << r.error;
      const cv::Mat ref = cv::imread(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
      EXPECT_EQ(max_difference(r.image, ref), 0.0) << "type " << type << " size " << size;
    }
  cv::Mat flt(8, 8, CV_32FC1);
  cv::randu(flt, 0.0, 1.0);
  const auto f = (tmp / "float.tif").string();
  ASSERT_TRUE(cv::imwrite(f, flt));
  EXPECT_TRUE(gd::read_tiff_page(f, 0).unsupported);
  const gd::ImageRead r = gd::read_image(f);
  ASSERT_FALSE(r.image.empty()) << r.error;
  EXPECT_EQ(r.image.depth(), CV_32F);
  EXPECT_EQ(max_difference(r.image, flt), 0.0);
}

// JPEG is left to OpenCV's libjpeg (through the plugin), so its pixels are what they always were.
TEST(ImageFile, JpegGoesThroughThePlugin) {
  gd::test::TempDir tmp;
  const auto f = (tmp / "a.jpg").string();
  ASSERT_TRUE(cv::imwrite(f, random_image(CV_8UC3, {40, 30}, 9)));
  const gd::ImageRead r = gd::read_image(f);
  ASSERT_FALSE(r.image.empty()) << r.error;
  EXPECT_EQ(max_difference(r.image, cv::imread(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR)), 0.0);
}

// The PNG encoder: every layout the sinks write decodes (by OpenCV) to the same pixels; other
// layouts are refused naming the output.
TEST(ImageFile, PngEncoderRoundTripsEveryLayout) {
  unsigned seed = 91;
  for (int type : {CV_8UC1, CV_16UC1, CV_8UC3, CV_8UC4})
    for (cv::Size size : {cv::Size{1, 1}, cv::Size{17, 5}, cv::Size{64, 48}}) {
      const cv::Mat img = random_image(type, size, seed++);
      const std::vector<std::uint8_t> png = gd::encode_png(img, "x.png");
      const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
      EXPECT_EQ(max_difference(back, img), 0.0) << "type " << type << " size " << size;
    }
  try {
    gd::encode_png(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), "out/x.png");
    FAIL() << "a float image was encoded";
  } catch (const gd::Error& e) {
    EXPECT_NE(std::string(e.what()).find("out/x.png"), std::string::npos) << e.what();
  }
}

// A TIFF stack written through libtiff reads back page by page, in OpenCV and in our source.
TEST(ImageFile, TiffStackRoundTrips) {
  gd::test::TempDir tmp;
  for (int type : {CV_8UC1, CV_16UC1}) {
    const auto f = tmp / ("stack" + std::to_string(type) + ".tif");
    std::vector<cv::Mat> pages;
    for (unsigned k = 0; k < 5; ++k) pages.push_back(random_image(type, {33, 21}, 100 + k));
    gd::write_tiff_stack(f, pages, f.string());
    EXPECT_EQ(gd::tiff_page_count(f.string()), 5);
    std::vector<cv::Mat> ref;
    ASSERT_TRUE(cv::imreadmulti(f.string(), ref, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR));
    ASSERT_EQ(ref.size(), 5u);
    auto src = gd::open_frames(f.string());
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(max_difference(ref[k], pages[k]), 0.0) << k;
      const auto fr = src->next();
      ASSERT_TRUE(fr.has_value());
      EXPECT_EQ(max_difference(fr->image, pages[k]), 0.0) << k;
    }
  }
  // Colour pages are stored as RGB and read back as BGR.
  const auto c = tmp / "colour.tif";
  const cv::Mat bgr = random_image(CV_8UC3, {9, 7}, 5);
  gd::write_tiff_stack(c, {bgr}, c.string());
  EXPECT_EQ(max_difference(cv::imread(c.string(), cv::IMREAD_ANYCOLOR), bgr), 0.0);
}

// The tools start without OpenCV's imgcodecs (and the ~140 libraries behind it): it is loaded
// only with the codec plugin, for a video or a rare image format.
TEST(ImageFile, ToolsDoNotLinkImgcodecs) {
  for (const char* name : {"piv", "track", "frames", "validate", "sim", "synthclip"}) {
    const auto p = gd::test::run_command("ldd " + gd::test::tool(name).string());
    ASSERT_EQ(p.exit_code, 0) << name << ": " << p.err;
    EXPECT_EQ(p.out.find("imgcodecs"), std::string::npos) << name << " links imgcodecs";
    EXPECT_EQ(p.out.find("libgdal"), std::string::npos) << name << " links GDAL";
  }
}

}  // namespace
