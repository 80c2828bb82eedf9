// PNG through libpng's own API (docs/architecture.md, "Safety of your data": one line per
// failure, no library noise); the rest through OpenCV.
#include "core/image_file.hpp"

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <vector>

#include <png.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

struct PngState {
  std::string error;
};

// libpng's error path: keep the reason, unwind to the setjmp in the reader (libpng is C: a C++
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

bool is_png(std::FILE* f) {
  png_byte sig[8] = {};
  const bool yes = std::fread(sig, 1, 8, f) == 8 && png_sig_cmp(sig, 0, 8) == 0;
  std::rewind(f);
  return yes;
}

ImageRead read_png(std::FILE* f) {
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

}  // namespace

ImageRead read_image(const std::string& file) {
  const std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.c_str(), "rb"));
  if (f && is_png(f.get())) return read_png(f.get());
  ImageRead out;
  try {
    out.image = cv::imread(file, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    out.error = e.msg;
  }
  return out;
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
