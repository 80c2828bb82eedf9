#include "core/png_codec.hpp"

#include <csetjmp>

#include <png.h>

#include <opencv2/core.hpp>

#include "core/error.hpp"

namespace gd {

namespace {

struct PngState {
  std::string error;
  std::vector<std::uint8_t>* out = nullptr;
};

// libpng's error path: keep the reason, unwind to the setjmp of the caller (libpng is C: a C++
// exception must not cross its frames).
void on_png_error(png_structp png, png_const_charp message) {
  static_cast<PngState*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}
// Warnings are recoverable by definition (the image decodes): not worth a line of their own.
void on_png_warning(png_structp, png_const_charp) {}

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int depth = 0, channels = 0;
};

// The setjmp scopes below hold no object with a destructor that a longjmp could skip, and
// change no local between setjmp and a possible longjmp.
bool read_png_header(png_structp png, png_infop info, std::FILE* f, PngHeader& h) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, f);
  png_read_info(png, info);
  const int colour = png_get_color_type(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
    png_set_expand_gray_1_2_4_to_8(png);
  if (colour & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);  // PNG is big-endian, cv::Mat native
  png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  h.width = png_get_image_width(png, info);
  h.height = png_get_image_height(png, info);
  h.depth = png_get_bit_depth(png, info);
  h.channels = png_get_channels(png, info);
  return true;
}

bool read_png_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<PngState*>(png_get_io_ptr(png))->out;
  out->insert(out->end(), data, data + n);
}
void flush_nothing(png_structp) {}

bool write_png_rows(png_structp png, png_infop info, PngState& state, const cv::Mat& m,
                    int compression, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, &state, append_bytes, flush_nothing);
  const int colour = m.channels() == 1   ? PNG_COLOR_TYPE_GRAY
                     : m.channels() == 3 ? PNG_COLOR_TYPE_RGB
                                         : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(m.cols), static_cast<png_uint_32>(m.rows),
               m.depth() == CV_16U ? 16 : 8, colour, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, compression);
  png_write_info(png, info);
  if (m.depth() == CV_16U) png_set_swap(png);
  if (m.channels() > 1) png_set_bgr(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

bool is_png(std::FILE* f) {
  png_byte sig[8] = {};
  const long at = std::ftell(f);
  const bool yes = std::fread(sig, 1, 8, f) == 8 && png_sig_cmp(sig, 0, 8) == 0;
  std::fseek(f, at, SEEK_SET);
  return yes;
}

ImageRead decode_png(std::FILE* f) {
  ImageRead out;
  PngState state;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_png_error, on_png_warning);
  if (png == nullptr) return {{}, "out of memory"};
  png_infop info = png_create_info_struct(png);
  struct Destroy {
    png_structp* png;
    png_infop* info;
    ~Destroy() { png_destroy_read_struct(png, *info ? info : nullptr, nullptr); }
  } const destroy{&png, &info};
  if (info == nullptr) return {{}, "out of memory"};
  PngHeader h;
  if (!read_png_header(png, info, f, h))
    return {{}, std::feof(f) ? "truncated (the file ends inside the header)" : state.error};
  if ((h.depth != 8 && h.depth != 16) || (h.channels != 1 && h.channels != 3))
    return {{},
            "unsupported PNG layout (" + std::to_string(h.channels) + " channels of " +
                std::to_string(h.depth) + " bits)"};
  cv::Mat m;
  try {
    m.create(static_cast<int>(h.height), static_cast<int>(h.width),
             CV_MAKETYPE(h.depth == 16 ? CV_16U : CV_8U, h.channels));
  } catch (const cv::Exception&) {
    return {{},
            "out of memory for a " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                " image"};
  }
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = m.ptr(static_cast<int>(y));
  if (!read_png_rows(png, info, rows.data()))
    return {{}, std::feof(f) ? "truncated (the file ends inside the image data)" : state.error};
  out.image = m;
  return out;
}

std::vector<std::uint8_t> encode_png(const cv::Mat& image, const std::string& where,
                                     int compression) {
  const bool grey = image.channels() == 1 && (image.depth() == CV_8U || image.depth() == CV_16U);
  const bool colour = (image.channels() == 3 || image.channels() == 4) && image.depth() == CV_8U;
  if (image.empty() || !(grey || colour))
    throw Error(where, "cannot encode the PNG: need 8/16-bit grey or 8-bit BGR(A) pixels");
  std::vector<std::uint8_t> bytes;
  PngState state;
  state.out = &bytes;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_png_error, on_png_warning);
  if (png == nullptr) throw Error(where, "cannot encode the PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  struct Destroy {
    png_structp* png;
    png_infop* info;
    ~Destroy() { png_destroy_write_struct(png, *info ? info : nullptr); }
  } const destroy{&png, &info};
  if (info == nullptr) throw Error(where, "cannot encode the PNG: out of memory");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr(y));
  if (!write_png_rows(png, info, state, image, compression, rows.data()))
    throw Error(where, "cannot encode the PNG: " + state.error);
  return bytes;
}

}  // namespace gd
