#include "core/tiff_file.hpp"

#include <tiffio.h>

#include <cstdarg>
#include <cstdio>
#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/io_error.hpp"

namespace gd {

namespace {

struct TiffMessages {
  std::string first_error;
};

int on_tiff_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  auto* m = static_cast<TiffMessages*>(user);
  if (m->first_error.empty()) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    m->first_error = std::string(module ? module : "libtiff") + ": " + buf;
  }
  return 1;
}

int on_tiff_warning(TIFF*, void*, const char*, const char*, va_list) {
  return 1;
}

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

TiffHandle open_tiff(const std::string& file, const char* mode, TiffMessages& msg) {
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts, on_tiff_error, &msg);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, on_tiff_warning, &msg);
  TiffHandle tif(TIFFOpenExt(file.c_str(), mode, opts));
  TIFFOpenOptionsFree(opts);
  return tif;
}

}  // namespace

bool is_tiff(std::FILE* f) {
  unsigned char sig[4] = {};
  const long at = std::ftell(f);
  const bool got = std::fread(sig, 1, 4, f) == 4;
  std::fseek(f, at, SEEK_SET);
  // Little- and big-endian classic TIFF (42) and BigTIFF (43).
  return got &&
         ((sig[0] == 'I' && sig[1] == 'I' && (sig[2] == 42 || sig[2] == 43) && sig[3] == 0) ||
          (sig[0] == 'M' && sig[1] == 'M' && sig[2] == 0 && (sig[3] == 42 || sig[3] == 43)));
}

long tiff_page_count(const std::string& file) {
  TiffMessages msg;
  TiffHandle tif = open_tiff(file, "r", msg);
  if (!tif)
    throw Error::at_frame(file, 0, "cannot decode: not a readable TIFF (" + msg.first_error + ")");
  long pages = 0;
  do {
    ++pages;
  } while (TIFFReadDirectory(tif.get()) == 1);
  if (!msg.first_error.empty())
    throw Error::at_frame(file, pages,
                          "cannot read page: TIFF truncated or corrupt (" + msg.first_error + ")");
  return pages;
}

TiffPage read_tiff_page(const std::string& file, long index) {
  TiffPage out;
  TiffMessages msg;
  TiffHandle tif = open_tiff(file, "r", msg);
  const auto fail = [&](const std::string& why) {
    out.read.error = msg.first_error.empty() ? why : why + " (" + msg.first_error + ")";
    return out;
  };
  if (!tif) return fail("not a readable TIFF");
  if (index > 0 && TIFFSetDirectory(tif.get(), static_cast<tdir_t>(index)) != 1)
    return fail("no page " + std::to_string(index));
  std::uint32_t width = 0, height = 0;
  std::uint16_t bits = 0, samples = 1, photometric = 0, planar = PLANARCONFIG_CONTIG,
                format = SAMPLEFORMAT_UINT;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  if (TIFFGetField(tif.get(), TIFFTAG_PHOTOMETRIC, &photometric) != 1) photometric = 0xffff;
  const bool grey = samples == 1 && photometric == PHOTOMETRIC_MINISBLACK;
  const bool colour = (samples == 3 || samples == 4) && photometric == PHOTOMETRIC_RGB;
  if (!(grey || colour) || (bits != 8 && bits != 16) || planar != PLANARCONFIG_CONTIG ||
      format != SAMPLEFORMAT_UINT || TIFFIsTiled(tif.get()) || width == 0 || height == 0) {
    out.unsupported = true;
    return out;
  }
  const int depth = bits == 16 ? CV_16U : CV_8U;
  cv::Mat raw;
  try {
    raw.create(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth, samples));
  } catch (const cv::Exception&) {
    return fail("out of memory for a " + std::to_string(width) + "x" + std::to_string(height) +
                " page");
  }
  if (TIFFScanlineSize(tif.get()) != static_cast<tmsize_t>(raw.step[0]))
    return fail("unexpected TIFF row size");
  for (std::uint32_t y = 0; y < height; ++y)
    if (TIFFReadScanline(tif.get(), raw.ptr(static_cast<int>(y)), y, 0) != 1)
      return fail("cannot read row " + std::to_string(y) + ": truncated or corrupt");
  if (!msg.first_error.empty()) return fail("corrupt page");
  if (samples == 1) {
    out.read.image = raw;
  } else {
    cv::cvtColor(raw, out.read.image, samples == 4 ? cv::COLOR_RGBA2BGR : cv::COLOR_RGB2BGR);
  }
  return out;
}

void write_tiff_stack(const std::filesystem::path& file, const std::vector<cv::Mat>& pages,
                      const std::string& where) {
  TiffMessages msg;
  TiffHandle tif = open_tiff(file.string(), "w", msg);
  const auto fail = [&](const std::string& why) {
    throw Error(where,
                write_failure_reason(
                    file, 0, why + (msg.first_error.empty() ? "" : " (" + msg.first_error + ")")));
  };
  if (!tif) fail("cannot create the TIFF stack");
  cv::Mat rgb;
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const cv::Mat& m = pages[p];
    const bool colour = m.channels() == 3;
    TIFF* t = tif.get();
    const bool set =
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(m.cols)) == 1 &&
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(m.rows)) == 1 &&
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, m.depth() == CV_16U ? 16 : 8) == 1 &&
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, colour ? 3 : 1) == 1 &&
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, colour ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK) ==
            1 &&
        TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) == 1 &&
        // Deflate: lossless and read by every common reader without plugins (Python's
        // tifffile needs imagecodecs for LZW; ImageJ, MATLAB and libtiff read both).
        TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE) == 1 &&
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t, 0)) == 1 &&
        TIFFSetField(t, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE) == 1 &&
        TIFFSetField(t, TIFFTAG_PAGENUMBER, static_cast<std::uint16_t>(p),
                     static_cast<std::uint16_t>(pages.size())) == 1;
    if (!set) fail("cannot write the TIFF stack");
    const cv::Mat* src = &m;
    if (colour) {
      cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
      src = &rgb;
    }
    for (int y = 0; y < src->rows; ++y)
      if (TIFFWriteScanline(t, const_cast<std::uint8_t*>(src->ptr(y)),
                            static_cast<std::uint32_t>(y), 0) != 1)
        fail("cannot write the TIFF stack");
    if (TIFFWriteDirectory(t) != 1) fail("cannot write the TIFF stack");
  }
  // TIFFClose flushes the last strips and the directory chain; its failure would otherwise be
  // silent, so the stack is read back by the caller.
  tif.reset();
  if (!msg.first_error.empty()) fail("cannot write the TIFF stack");
}

}  // namespace gd
