#pragma once
// One still image read from a file, the way every tool reads frames, masks and backgrounds,
// without loading OpenCV's imgcodecs (~140 shared libraries, 0.15–0.3 s at every process
// start): PNG through libpng (core/png_codec), TIFF through libtiff (core/tiff_file), BMP and
// 8-bit binary PNM through stb_image (Debian's libstb); any other format, or a layout those leave
// out, through the codec plugin (OpenCV's imgcodecs inside gd_video.so, loaded only then).
#include <string>

#include <opencv2/core/mat.hpp>

#include "core/png_codec.hpp"

namespace gd {

// 8- or 16-bit, grey or BGR (alpha dropped), as OpenCV's IMREAD_ANYDEPTH | IMREAD_ANYCOLOR
// gives it; a TIFF's first page. Empty image (and `error` when the decoder gave a reason) on
// failure.
ImageRead read_image(const std::string& file);

// The image as one grey channel (colour converted, alpha dropped), 8- or 16-bit; throws
// gd::Error naming the file ("cannot read the WHAT image: why") when it does not decode.
cv::Mat read_grey_image(const std::string& file, const std::string& what);

}  // namespace gd
