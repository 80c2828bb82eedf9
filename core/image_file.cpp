#include "core/image_file.hpp"

#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <stb_image.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/image_integrity.hpp"
#include "core/tiff_file.hpp"
#include "core/video_backend.hpp"

namespace gd {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// BMP ("BM") and 8-bit binary PGM/PPM ("P5"/"P6"): formats stb_image decodes exactly (lossless,
// one way to read them). JPEG is left to OpenCV's libjpeg so that its pixels stay what they were.
bool is_stb_format(std::FILE* f) {
  char sig[2] = {};
  const long at = std::ftell(f);
  const bool got = std::fread(sig, 1, 2, f) == 2;
  std::fseek(f, at, SEEK_SET);
  return got &&
         ((sig[0] == 'B' && sig[1] == 'M') || (sig[0] == 'P' && (sig[1] == '5' || sig[1] == '6')));
}

// stb gives RGB(A) in file order; cv::Mat wants BGR. Empty on a layout stb does not read
// (RLE-compressed BMP, say): the plugin gets it then.
cv::Mat decode_stb(std::FILE* f) {
  std::vector<unsigned char> bytes;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    std::rewind(f);
    if (size > 0) {
      bytes.resize(static_cast<std::size_t>(size));
      bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
    }
  }
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX)) return {};
  const auto* data = bytes.data();
  const int len = static_cast<int>(bytes.size());
  int w = 0, h = 0, comp = 0;
  if (stbi_info_from_memory(data, len, &w, &h, &comp) != 1) return {};
  // 16-bit PNM: stb 2.27 (Debian 12) leaves the file's big-endian samples unswapped, so those go
  // to the plugin; BMP has no 16-bit channels.
  if (stbi_is_16_bit_from_memory(data, len) == 1) return {};
  // Grey stays one channel, grey+alpha becomes grey, colour keeps three (alpha dropped).
  const int want = comp <= 2 ? 1 : 3;
  struct Free {
    void operator()(void* p) const { stbi_image_free(p); }
  };
  std::unique_ptr<void, Free> pixels(stbi_load_from_memory(data, len, &w, &h, &comp, want));
  if (!pixels) return {};
  const cv::Mat view(h, w, CV_MAKETYPE(CV_8U, want), pixels.get());
  cv::Mat out;
  if (want == 1) return view.clone();
  // stb expands a palette to RGB; a grey palette (8-bit grey BMPs) stays one channel, as
  // OpenCV decodes it.
  const auto* p = static_cast<const unsigned char*>(pixels.get());
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  bool grey = true;
  for (std::size_t k = 0; k < n && grey; ++k)
    grey = p[3 * k] == p[3 * k + 1] && p[3 * k] == p[3 * k + 2];
  if (grey) {
    out.create(h, w, CV_8U);
    auto* o = out.ptr<unsigned char>();
    for (std::size_t k = 0; k < n; ++k) o[k] = p[3 * k];
    return out;
  }
  cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  return out;
}

ImageRead from_plugin(const std::string& file, long page) {
  try {
    return video_backend().read_image(file, page);
  } catch (const Error& e) {
    return {{}, e.what()};
  }
}

}  // namespace

ImageRead read_image(const std::string& file) {
  const std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "rb"));
  if (!f) return {{}, ""};
  if (is_png(f.get())) return decode_png(f.get());
  if (is_tiff(f.get())) {
    TiffPage p = read_tiff_page(file, 0);
    return p.unsupported ? from_plugin(file, 0) : p.read;
  }
  if (std::string t = image_truncation(f.get()); !t.empty()) return {{}, std::move(t)};
  if (is_stb_format(f.get())) {
    cv::Mat m = decode_stb(f.get());
    if (!m.empty()) return {m, ""};
  }
  return from_plugin(file, -1);
}

cv::Mat read_grey_image(const std::string& file, const std::string& what) {
  ImageRead r = read_image(file);
  if (r.image.empty())
    throw Error(file,
                "cannot read the " + what + " image" + (r.error.empty() ? "" : ": " + r.error));
  if (r.image.channels() > 1)
    cv::cvtColor(r.image, r.image,
                 r.image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return r.image;
}

}  // namespace gd
