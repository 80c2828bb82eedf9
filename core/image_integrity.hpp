#pragma once
// Whether an image file is whole, for the formats whose decoders fill a short file silently:
// stb_image reads a truncated BMP's missing rows as zeros, and libjpeg pads a truncated JPEG with
// grey after a warning that OpenCV does not pass on. A truncated frame must be an error naming
// the file, not a frame of black or grey that PIV and the tracker take for data.
#include <cstdio>
#include <string>

namespace gd {

// The reason `f` (an open image file; its position is kept) is truncated, e.g. "truncated: the
// pixels need 49,206 bytes and the file holds 20,000"; empty when it is whole or is not an
// uncompressed BMP or a JPEG.
std::string image_truncation(std::FILE* f);

}  // namespace gd
