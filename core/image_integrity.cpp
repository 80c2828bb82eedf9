#include "core/image_integrity.hpp"

#include <cstdint>
#include <cstdlib>
#include <vector>

namespace gd {

namespace {

std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
std::uint16_t le16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | p[1] << 8);
}

std::vector<unsigned char> whole_file(std::FILE* f) {
  std::vector<unsigned char> bytes;
  if (std::fseek(f, 0, SEEK_END) != 0) return bytes;
  const long size = std::ftell(f);
  std::rewind(f);
  if (size <= 0) return bytes;
  bytes.resize(static_cast<std::size_t>(size));
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
  return bytes;
}

// BITMAPFILEHEADER (14 bytes) then an info header of at least 40: the pixel array starts at
// bfOffBits and holds |height| rows of ((width·bpp + 31) / 32)·4 bytes when uncompressed
// (BI_RGB, BI_BITFIELDS); RLE sizes are not known without decoding and are left to the decoder.
std::string bmp_truncation(const std::vector<unsigned char>& b) {
  if (b.size() < 54) return "truncated: the file ends inside the BMP header";
  const std::uint32_t offset = le32(&b[10]);
  const std::uint32_t info = le32(&b[14]);
  if (info < 40) return {};  // OS/2 1.x header: left to the decoder
  const auto width = static_cast<std::int32_t>(le32(&b[18]));
  const auto height = static_cast<std::int32_t>(le32(&b[22]));
  const std::uint16_t bpp = le16(&b[28]);
  const std::uint32_t compression = le32(&b[30]);
  if (compression != 0 && compression != 3) return {};
  if (width <= 0 || height == 0 || bpp == 0) return {};
  const std::uint64_t row = (static_cast<std::uint64_t>(width) * bpp + 31) / 32 * 4;
  const std::uint64_t need = offset + row * static_cast<std::uint64_t>(std::llabs(height));
  if (b.size() >= need) return {};
  return "truncated: the BMP's pixels end at byte " + std::to_string(need) +
         " and the file holds " + std::to_string(b.size());
}

// Entropy-coded data stuffs every 0xFF with 0x00, so markers are unambiguous: a whole JPEG has
// its end-of-image marker (FF D9) after its last start-of-scan (FF DA).
std::string jpeg_truncation(const std::vector<unsigned char>& b) {
  std::size_t last_sos = 0;
  bool eoi_after = false;
  for (std::size_t i = 2; i + 1 < b.size(); ++i) {
    if (b[i] != 0xFF) continue;
    if (b[i + 1] == 0xDA) {
      last_sos = i;
      eoi_after = false;
    } else if (b[i + 1] == 0xD9) {
      eoi_after = true;
    }
  }
  if (last_sos == 0) return "truncated: the JPEG has no image data (no start-of-scan marker)";
  if (!eoi_after) return "truncated: the JPEG ends inside its image data (no end-of-image marker)";
  return {};
}

}  // namespace

std::string image_truncation(std::FILE* f) {
  const long at = std::ftell(f);
  unsigned char sig[3] = {};
  const bool got = std::fread(sig, 1, 3, f) == 3;
  std::fseek(f, at, SEEK_SET);
  if (!got) return {};
  const bool bmp = sig[0] == 'B' && sig[1] == 'M';
  const bool jpeg = sig[0] == 0xFF && sig[1] == 0xD8 && sig[2] == 0xFF;
  if (!bmp && !jpeg) return {};
  const std::vector<unsigned char> bytes = whole_file(f);
  std::fseek(f, at, SEEK_SET);
  return bmp ? bmp_truncation(bytes) : jpeg_truncation(bytes);
}

}  // namespace gd
