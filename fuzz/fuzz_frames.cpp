// libFuzzer target: the frame readers (core/frame_source.hpp) for one container, chosen by the
// extension this file is compiled with (GD_FUZZ_EXTENSION: ".png", ".tif", ".bmp", ".avi").
// Every input must give frames or a gd::Error; the first frames are decoded in full.
#include <cstdint>
#include <cstdlib>

#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // OpenCV's own cap on decoded images (default 2^30 pixels) would let one header ask for
  // gigabytes, past libFuzzer's memory limit; 2^24 pixels is 16 MB per 8-bit frame.
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "16777216", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gd::fuzz::InputFile file(GD_FUZZ_EXTENSION);
  try {
    auto src = gd::open_frames(file.write(data, size).string());
    for (int k = 0; k < 8; ++k) {
      auto f = src->next();
      if (!f) break;
      if (f->image.empty()) std::abort();  // a frame is never empty
    }
  } catch (const gd::Error&) {
  }
  return 0;
}
