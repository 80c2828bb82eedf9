#pragma once
// What footage a derived file (a PIV field, a track folder) came from, so that a tool pairing
// two derived files can refuse a pair from different footage (a PIV file of another clip picked
// up beside a track folder once gave "agree" on every PIV metric). The fingerprint is of the
// footage itself, not of the frames a tool analysed: its size, its frame count and a content hash
// of its first, middle and last frames, so the same clip fingerprints alike under any frame
// range, stride or path, and a renamed copy still pairs with its analyses.
#include <optional>
#include <string>
#include <vector>

#include "core/frame_source.hpp"

namespace gd {

// The root attribute (HDF5) or summary key (JSON) that holds a fingerprint's JSON text.
inline constexpr const char* kAttrFootage = "footage";

struct FootageFingerprint {
  std::string inputs;  // the footage as given (for messages only)
  int width = 0, height = 0;
  long frames = 0;
  std::string hash;    // FNV-1a 64 of the sampled frames' pixels and their indices
  std::string camera;  // the camera header's JSON (FrameSource::camera_header), or empty

  std::string to_json() const;
  // nullopt for text that is not a fingerprint (a file written before they were).
  static std::optional<FootageFingerprint> from_json(const std::string& text);
  bool same_footage(const FootageFingerprint& o) const {
    return width == o.width && height == o.height && frames == o.frames && hash == o.hash;
  }
  // "512x384 px, 250 frames, content 0123abcd... (clip.avi)"
  std::string describe() const;
};

// Opens the footage afresh and samples it (three frames; every frame is read when the container
// cannot seek or does not say how many frames it holds). gd::Error when it cannot be read.
FootageFingerprint fingerprint_footage(const std::vector<std::string>& specs,
                                       const FrameSourceOptions& opt = {});

// Refuses (gd::Error naming both files) a pair whose fingerprints differ; a file without one
// (written before fingerprints) is let through, with a warning on stderr unless quiet.
void check_same_footage(const std::string& a_file, const std::string& a_fingerprint,
                        const std::string& b_file, const std::string& b_fingerprint,
                        bool quiet = false);

}  // namespace gd
