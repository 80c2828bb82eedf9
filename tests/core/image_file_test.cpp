// core/image_file: PNG through libpng decodes every layout the same as OpenCV does, reports a
// broken file with a reason, and keeps libpng's warnings off stderr.
#include "core/image_file.hpp"

#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

}  // namespace
