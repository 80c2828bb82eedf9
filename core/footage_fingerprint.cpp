#include "core/footage_fingerprint.hpp"

#include <iostream>

#include <nlohmann/json.hpp>

#include "core/content_hash.hpp"
#include "core/error.hpp"

namespace gd {

std::string FootageFingerprint::to_json() const {
  nlohmann::json j{
      {"inputs", inputs}, {"width", width}, {"height", height}, {"frames", frames}, {"hash", hash}};
  if (!camera.empty()) j["camera"] = nlohmann::json::parse(camera);
  return j.dump();
}

std::optional<FootageFingerprint> FootageFingerprint::from_json(const std::string& text) {
  if (text.empty()) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(text);
    FootageFingerprint f;
    f.inputs = j.value("inputs", "");
    f.width = j.at("width").get<int>();
    f.height = j.at("height").get<int>();
    f.frames = j.at("frames").get<long>();
    f.hash = j.at("hash").get<std::string>();
    if (j.contains("camera")) f.camera = j["camera"].dump();
    return f;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

std::string FootageFingerprint::describe() const {
  return std::to_string(width) + "x" + std::to_string(height) + " px, " + std::to_string(frames) +
         " frames, content " + hash + (inputs.empty() ? "" : " (" + inputs + ")");
}

namespace {

void add_frame(std::string& bytes, const Frame& f) {
  bytes += std::to_string(f.index) + ":";
  const cv::Mat m = f.image.isContinuous() ? f.image : f.image.clone();
  bytes.append(reinterpret_cast<const char*>(m.data), m.total() * m.elemSize());
}

}  // namespace

FootageFingerprint fingerprint_footage(const std::vector<std::string>& specs,
                                       const FrameSourceOptions& opt) {
  FootageFingerprint fp;
  for (const auto& s : specs) fp.inputs += (fp.inputs.empty() ? "" : " ") + s;
  auto src = open_frames(specs, opt);
  std::string bytes;
  long n = src->size();
  if (src->random_access() && n > 0) {
    for (const long k : {0L, n / 2, n - 1}) add_frame(bytes, src->at(k));
  } else {
    // A container that cannot seek or count: count the frames, then read again to the sampled.
    long count = 0;
    while (src->next()) ++count;
    n = count;
    if (n > 0) {
      auto again = open_frames(specs, opt);
      long i = 0;
      while (auto f = again->next()) {
        if (i == 0 || i == n / 2 || i == n - 1) add_frame(bytes, *f);
        ++i;
      }
    }
  }
  if (n <= 0) throw Error(fp.inputs, "no frame to fingerprint");
  const cv::Size sz = src->frame_size();
  fp.width = sz.width;
  fp.height = sz.height;
  fp.frames = n;
  fp.hash = fnv1a64_hex(bytes);
  fp.camera = src->camera_header();
  return fp;
}

void check_same_footage(const std::string& a_file, const std::string& a_fingerprint,
                        const std::string& b_file, const std::string& b_fingerprint, bool quiet) {
  const auto a = FootageFingerprint::from_json(a_fingerprint);
  const auto b = FootageFingerprint::from_json(b_fingerprint);
  if (!a || !b) {
    if (!quiet)
      std::cerr << "warning: " << (!a ? a_file : b_file)
                << " does not record its footage (written before fingerprints): cannot check that "
                << a_file << " and " << b_file << " come from the same footage\n";
    return;
  }
  if (!a->same_footage(*b))
    throw Error(a_file, "not from the footage of " + b_file + ": " + a->describe() + " against " +
                            b->describe());
}

}  // namespace gd
