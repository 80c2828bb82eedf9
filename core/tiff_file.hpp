#pragma once
// TIFF pages through libtiff itself, with per-file error handlers (a truncated stack otherwise
// just looks shorter, and libtiff's messages would reach stderr). The common layouts (8/16-bit
// grey, 8/16-bit RGB or RGBA, stripped) are decoded here; any other one is left to the codec
// plugin (core/video_backend: OpenCV's imgcodecs, loaded only then).
#include <filesystem>
#include <string>
#include <vector>

#include "core/png_codec.hpp"

namespace gd {

// True when the file starts with a TIFF signature (the position is restored).
bool is_tiff(std::FILE* f);

// Number of pages; Error naming the first page that cannot be reached or read.
long tiff_page_count(const std::string& file);

// Page `index` as OpenCV's IMREAD_ANYDEPTH | IMREAD_ANYCOLOR gives it (grey, or BGR with alpha
// dropped). `unsupported` is set, with an empty image, for a layout this reader leaves to the
// plugin.
struct TiffPage {
  ImageRead read;
  bool unsupported = false;
};
TiffPage read_tiff_page(const std::string& file, long index);

// Writes every page (8/16-bit grey or 8-bit BGR, deflate-compressed) to `file` and
// checks every libtiff call; throws gd::Error naming `where` with the reason.
void write_tiff_stack(const std::filesystem::path& file, const std::vector<cv::Mat>& pages,
                      const std::string& where);

}  // namespace gd
