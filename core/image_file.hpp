#pragma once
// One still image read from a file, the way every tool reads frames, masks and backgrounds.
// PNG goes through libpng with the tool's own handlers, so libpng's warnings (a bad CRC in an
// ancillary chunk, an odd colour profile: recoverable, the pixels are fine) never reach stderr
// ahead of the tool's own line, and a broken file is reported with libpng's reason. Every other
// format goes through OpenCV's imgcodecs, whose logging the CLI silences (core/cli).
#include <string>

#include <opencv2/core/mat.hpp>

namespace gd {

struct ImageRead {
  // PNG: 8- or 16-bit, grey or BGR, alpha dropped; other formats as imgcodecs decodes them
  // (IMREAD_ANYDEPTH | IMREAD_ANYCOLOR). Empty on failure.
  cv::Mat image;
  std::string error;  // why it failed ("" when it did not, or when the decoder gave no reason)
};

ImageRead read_image(const std::string& file);

// The image as one grey channel (colour converted, alpha dropped), 8- or 16-bit; throws
// gd::Error naming the file ("cannot read the WHAT image: why") when it does not decode.
cv::Mat read_grey_image(const std::string& file, const std::string& what);

}  // namespace gd
