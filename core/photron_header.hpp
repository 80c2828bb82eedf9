#pragma once
// The header of a Photron FASTCAM recording (the paper's camera, a FASTCAM SA-Z): the plain-text
// `.cih` ("Key : Value" lines) or the `.cihx` (a binary preamble, then XML between <cih> and
// </cih>), beside the `.mraw` that holds the frames back to back, row-major, no padding:
// 8-bit (one byte a pixel), 16-bit (two bytes, little-endian; the `effective` bits of the
// sensor sit on the lower or higher side) or 12-bit packed (two pixels in three bytes, the first
// pixel's high eight bits, then its low four bits and the second's high four, then the second's
// low eight: pyMRAW's layout). Colour recordings store 24-bit RGB.
#include <filesystem>
#include <string>

namespace gd {

struct PhotronHeader {
  std::filesystem::path header;  // the .cih or .cihx file
  std::filesystem::path mraw;    // its frames
  int width = 0, height = 0;
  int bits = 0;                 // bits a pixel in the .mraw: 8, 12, 16 (grey) or 24 (RGB)
  int effective_bits = 0;       // the sensor's bits within them (12 on a SA-Z)
  bool effective_high = false;  // effective bits on the higher side of 16
  bool colour = false;
  double fps = 0;        // record rate
  long frames = 0;       // total frames in the .mraw
  long recorded = 0;     // original total frames of the recording (the .mraw may hold fewer)
  long start_frame = 0;  // the recording's number of the first frame held
  std::string camera;    // camera type
  // Bytes one frame takes in the .mraw.
  long long frame_bytes() const { return static_cast<long long>(width) * height * bits / 8; }
};

// True for the names a Photron recording goes by (.cih, .cihx, .mraw).
bool is_photron_name(const std::filesystem::path& p);

// Reads the header of `file` (.cih, .cihx, or a .mraw with its header of the same stem beside
// it) and checks it against the .mraw's size; Error naming the file and the reason otherwise
// (no header, a missing key, an unknown bit depth, a .mraw shorter or longer than the header
// says).
PhotronHeader read_photron_header(const std::filesystem::path& file);

}  // namespace gd
