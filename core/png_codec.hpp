#pragma once
// PNG through libpng's own API, with the tool's own error and warning handlers: libpng's
// warnings (a bad CRC in an ancillary chunk, an odd colour profile: recoverable, the pixels are
// fine) never reach stderr ahead of the tool's line, a broken file is reported with libpng's
// reason, and no process pays for OpenCV's imgcodecs (~140 shared libraries) to read or write one.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace gd {

struct ImageRead {
  cv::Mat image;      // empty on failure
  std::string error;  // why it failed ("" when it did not, or when the decoder gave no reason)
};

// True when the file starts with the PNG signature (the position is restored).
bool is_png(std::FILE* f);
// 8- or 16-bit, grey or BGR (palette expanded, alpha dropped), as OpenCV's
// IMREAD_ANYDEPTH | IMREAD_ANYCOLOR decodes it.
ImageRead decode_png(std::FILE* f);

// 8- or 16-bit grey, 8-bit BGR or BGRA; throws gd::Error naming `where` for any other layout.
std::vector<std::uint8_t> encode_png(const cv::Mat& image, const std::string& where,
                                     int compression = 3);

}  // namespace gd
