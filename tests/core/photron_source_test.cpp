// Photron FASTCAM recordings (core/photron_header.hpp): the real SA-Z files of
// ../shared/real/photron decode with their size, frame count and rate from the header; 8-,
// 12- (packed) and 16-bit recordings written by the documented layout, under .cih and .cihx
// headers, read back pixel for pixel; bad recordings are one-line errors naming the file.
// (Pixel-for-pixel against pyMRAW itself: bench/core/photron_vs_pymraw, bench/RESULTS.md.)
#include <fstream>
#include <random>

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/footage_fingerprint.hpp"
#include "core/frame_source.hpp"
#include "core/photron_header.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using gd::test::TempDir;

const fs::path kReal = gd::test::source_dir() / "../shared/real/photron";

std::string cih_text(int w, int h, int bits, long frames, double fps, const std::string& colour,
                     int effective = 12) {
  return "#Camera Information Header\nDate : 2026/12/22\nCamera Type : FASTCAM SA-Z test\n"
         "Record Rate(fps) : " +
         std::to_string(static_cast<long>(fps)) + "\nTotal Frame : " + std::to_string(frames) +
         "\nOriginal Total Frame : " + std::to_string(frames + 5) +
         "\nStart Frame : 7\nImage Width : " + std::to_string(w) +
         "\nImage Height : " + std::to_string(h) + "\nColor Type : " + colour +
         "\nColor Bit : " + std::to_string(bits) +
         "\nFile Format : MRaw\nEffectiveBit Depth : " + std::to_string(effective) +
         "\nEffectiveBit Side : Lower\n\nEND\n";
}

std::string cihx_text(int w, int h, int bits, long frames, double fps) {
  const std::string res = "<resolution><width>" + std::to_string(w) + "</width><height>" +
                          std::to_string(h) + "</height></resolution>";
  // A binary preamble as the camera software writes one, then the XML.
  return std::string("\x01\x02\x00\x7fpreamble\n", 13) +
         "<?xml version='1.0' encoding='UTF-8'?>\n<cih>\n<imageFileInfo>"
         "<fileFormat>Mraw</fileFormat><resolution><width>1</width><height>1</height>"
         "</resolution></imageFileInfo>\n<imageDataInfo>" +
         res + "<colorInfo><type>Mono</type><bit>" + std::to_string(bits) +
         "</bit></colorInfo><effectiveBit><depth>12</depth><side>Lower</side></effectiveBit>"
         "</imageDataInfo>\n<frameInfo><recordedFrame>" +
         std::to_string(frames) + "</recordedFrame><totalFrame>" + std::to_string(frames) +
         "</totalFrame><startFrame>0</startFrame></frameInfo>\n<recordInfo><recordRate>" +
         std::to_string(static_cast<long>(fps)) +
         "</recordRate></recordInfo>\n<deviceInfo><deviceName>SA-Z</deviceName></deviceInfo>\n"
         "</cih>\n";
}

// Frames of random counts below 2^bits (seeded), and their bytes in the documented layout.
std::vector<cv::Mat> random_frames(int w, int h, int bits, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, (1 << std::min(bits, 16)) - 1);
  std::vector<cv::Mat> out;
  for (int k = 0; k < n; ++k) {
    cv::Mat m(h, w, bits == 8 ? CV_8U : CV_16U);
    for (int i = 0; i < w * h; ++i) {
      if (bits == 8)
        m.ptr<std::uint8_t>()[i] = static_cast<std::uint8_t>(d(rng));
      else
        m.ptr<std::uint16_t>()[i] = static_cast<std::uint16_t>(d(rng));
    }
    out.push_back(m);
  }
  return out;
}

std::string mraw_bytes(const std::vector<cv::Mat>& frames, int bits) {
  std::string s;
  for (const auto& m : frames) {
    const int n = static_cast<int>(m.total());
    for (int i = 0; i < n; ++i) {
      if (bits == 8) {
        s += static_cast<char>(m.ptr<std::uint8_t>()[i]);
      } else if (bits == 16) {
        const std::uint16_t v = m.ptr<std::uint16_t>()[i];
        s += static_cast<char>(v & 0xFF);
        s += static_cast<char>(v >> 8);
      } else if (i % 2 == 0) {  // 12-bit: two pixels in three bytes, high bits first
        const std::uint16_t a = m.ptr<std::uint16_t>()[i], b = m.ptr<std::uint16_t>()[i + 1];
        s += static_cast<char>(a >> 4);
        s += static_cast<char>((a & 0x0F) << 4 | b >> 8);
        s += static_cast<char>(b & 0xFF);
      }
    }
  }
  return s;
}

void write(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

double max_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  double mx = 0;
  cv::minMaxLoc(d.reshape(1), nullptr, &mx);
  return mx;
}

gd::Error error_opening(const std::string& spec) {
  try {
    auto s = gd::open_frames(spec);
    while (s->next()) {
    }
  } catch (const gd::Error& e) {
    return e;
  }
  ADD_FAILURE() << spec << ": no error";
  return gd::Error("", "");
}

TEST(Photron, TheRealSaZRecordingDecodesWithItsHeader) {
  const fs::path cihx = kReal / "pymraw_beam_16bit/beam.cihx";
  if (!fs::exists(cihx)) GTEST_SKIP() << cihx << " absent: the real recording is not checked";
  auto s = gd::open_frames(cihx.string());
  EXPECT_EQ(s->size(), 4);
  EXPECT_EQ(s->frame_size(), cv::Size(1024, 80));  // before a frame is read, as piv needs it
  EXPECT_EQ(s->depth(), CV_16U);
  EXPECT_DOUBLE_EQ(s->fps(), 50000.0);
  // The .mraw's bytes, little-endian 16-bit, are the frames.
  std::ifstream raw(kReal / "pymraw_beam_16bit/beam.mraw", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(raw)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), 4u * 1024 * 80 * 2);
  auto via_mraw = gd::open_frames((kReal / "pymraw_beam_16bit/beam.mraw").string());
  int max_count = 0;
  for (long k = 0; k < 4; ++k) {
    const auto f = s->next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.cols, 1024);
    EXPECT_EQ(f->image.rows, 80);
    EXPECT_EQ(f->image.depth(), CV_16U);
    EXPECT_NEAR(f->time_s, k / 50000.0, 1e-15);
    long differ = 0;
    for (int i = 0; i < 1024 * 80; ++i) {
      const auto* b =
          reinterpret_cast<const unsigned char*>(bytes.data()) + 2 * (k * 1024 * 80 + i);
      const int v = b[0] | b[1] << 8;
      differ += f->image.ptr<std::uint16_t>()[i] != v;
      max_count = std::max(max_count, v);
    }
    EXPECT_EQ(differ, 0) << "frame " << k;
    EXPECT_EQ(max_diff(via_mraw->at(k).image, f->image), 0.0) << "the .mraw opens the same";
  }
  EXPECT_LT(max_count, 4096);  // 12 effective bits on the lower side
  EXPECT_GT(max_count, 255);
  const auto h = gd::read_photron_header(cihx);
  EXPECT_EQ(h.recorded, 400);
  EXPECT_EQ(h.effective_bits, 12);
  EXPECT_FALSE(h.effective_high);
  EXPECT_EQ(h.camera, "FASTCAM SA-Z type 2100K-M-64GB");
  // The header rides along in the footage's fingerprint, which piv and track record in every
  // output, and in `frames`' summary.
  const auto fp = gd::fingerprint_footage({cihx.string()});
  const auto cam = nlohmann::json::parse(fp.camera);
  EXPECT_EQ(cam.at("record_rate_fps").get<double>(), 50000.0);
  EXPECT_EQ(cam.at("recorded_frames").get<long>(), 400);
  EXPECT_EQ(cam.at("total_frames").get<long>(), 4);
  EXPECT_EQ(cam.at("width").get<int>(), 1024);
  EXPECT_EQ(gd::FootageFingerprint::from_json(fp.to_json())->camera, fp.camera);
  const auto fr = gd::test::run_command(gd::test::tool("frames").string() + " -q " + cihx.string());
  ASSERT_EQ(fr.exit_code, 0) << fr.err;
  EXPECT_EQ(nlohmann::json::parse(fr.out).at("camera").at("camera").get<std::string>(),
            "FASTCAM SA-Z type 2100K-M-64GB");
  // The plain-text .cih of a SA-Z: every key this reader needs is there.
  const fs::path cih = kReal / "sample_60k_16bit_header_only.cih";
  TempDir tmp;
  fs::copy_file(cih, tmp / "s.cih");
  write(tmp / "s.mraw", std::string(12ul * 896 * 368 * 2, '\0'));
  const auto hc = gd::read_photron_header(tmp / "s.cih");
  EXPECT_EQ(hc.width, 896);
  EXPECT_EQ(hc.height, 368);
  EXPECT_EQ(hc.frames, 12);
  EXPECT_EQ(hc.recorded, 677);
  EXPECT_DOUBLE_EQ(hc.fps, 60000);
  EXPECT_EQ(hc.start_frame, 49300);
}

TEST(Photron, EightTwelveAndSixteenBitRoundTripUnderBothHeaders) {
  struct Case {
    int bits, w, h;
    bool xml;
  };
  const std::vector<Case> cases{{8, 64, 48, false},  {12, 64, 48, false}, {16, 64, 48, false},
                                {8, 37, 22, true},   {12, 38, 21, true},  {16, 37, 22, true},
                                {12, 1024, 80, true}};
  unsigned seed = 11;
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.bits) + " bit " + std::to_string(c.w) + "x" +
                 std::to_string(c.h) + (c.xml ? " cihx" : " cih"));
    TempDir tmp;
    const auto frames = random_frames(c.w, c.h, c.bits == 16 ? 12 : c.bits, 5, seed++);
    const fs::path header = tmp / (c.xml ? "rec.cihx" : "rec.cih");
    write(header, c.xml ? cihx_text(c.w, c.h, c.bits, 5, 20000)
                        : cih_text(c.w, c.h, c.bits, 5, 20000, "Mono"));
    write(tmp / "rec.mraw", mraw_bytes(frames, c.bits));
    auto s = gd::open_frames(header.string());
    ASSERT_EQ(s->size(), 5);
    EXPECT_DOUBLE_EQ(s->fps(), 20000);
    for (int k = 0; k < 5; ++k) {
      const auto f = s->next();
      ASSERT_TRUE(f);
      EXPECT_EQ(f->image.depth(), c.bits == 8 ? CV_8U : CV_16U);
      EXPECT_EQ(max_diff(f->image, frames[static_cast<std::size_t>(k)]), 0.0) << "frame " << k;
    }
    EXPECT_EQ(max_diff(s->at(3).image, frames[3]), 0.0);  // random access
  }
}

TEST(Photron, ColourRecordingsReadAsGrey) {
  TempDir tmp;
  write(tmp / "c.cih", cih_text(4, 2, 24, 1, 1000, "Color", 8));
  std::string rgb;
  for (int i = 0; i < 8; ++i) rgb += std::string{char(200), char(100), char(50)};
  write(tmp / "c.mraw", rgb);
  const auto f = gd::open_frames((tmp / "c.cih").string())->next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.channels(), 1);
  // ITU-R 601 weights of R, G, B = 200, 100, 50.
  EXPECT_NEAR(f->image.at<std::uint8_t>(0, 0), 0.299 * 200 + 0.587 * 100 + 0.114 * 50, 1.0);
}

TEST(Photron, BadRecordingsAreOneLineErrorsNamingTheFile) {
  TempDir tmp;
  const auto frames = random_frames(16, 8, 12, 3, 5);
  const std::string mraw = mraw_bytes(frames, 12);
  struct Case {
    std::string what, header, mraw, open, expect;
  };
  const std::string good = cih_text(16, 8, 12, 3, 1000, "Mono");
  std::string no_width = good;
  no_width.erase(no_width.find("Image Width"), no_width.find('\n', no_width.find("Image Width")) -
                                                   no_width.find("Image Width") + 1);
  const std::vector<Case> cases{
      {"truncated", good, mraw.substr(0, mraw.size() - 10), "r.cih", "r.mraw: truncated"},
      {"longer than the header says", good, mraw + std::string(144, '\0'), "r.cih",
       "header and frames disagree"},
      {"unknown bit depth", cih_text(16, 8, 10, 3, 1000, "Mono"), mraw, "r.cih",
       "Color Bit 10: unknown bit depth"},
      {"a missing key", no_width, mraw, "r.cih", "'Image Width': missing"},
      {"not a header", "hello\n", mraw, "r.cih", "not a Photron .cih header"},
      {"a .mraw alone", "", mraw, "r.mraw", "no Photron header beside it"},
      {"a header alone", good, "", "r.cih", "no r.mraw beside it"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir d;
    if (!c.header.empty()) write(d / "r.cih", c.header);
    if (!c.mraw.empty()) write(d / "r.mraw", c.mraw);
    const gd::Error e = error_opening((d / c.open).string());
    const std::string msg = e.what();
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_NE(msg.find(d.path().string()), std::string::npos) << "names the file: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

}  // namespace
