// A Photron FASTCAM recording (.cih/.cihx + .mraw, core/photron_header.hpp) as a frame source:
// its frame rate and frame count from the header, frames read one at a time from their offset
// (recordings run to gigabytes), unpacked to 8- or 16-bit grey with the stored values kept (a
// 12-bit sensor's counts stay 0–4095, as pyMRAW gives them).
#include <cstdint>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/frame_source.hpp"
#include "core/photron_header.hpp"

namespace gd {

namespace {

class PhotronSource final : public FrameSource {
 public:
  PhotronSource(PhotronHeader h, const FrameSourceOptions& opt)
      : FrameSource(h.header.string(), opt.fps > 0 ? opt.fps : h.fps),
        h_(std::move(h)),
        in_(h_.mraw, std::ios::binary) {
    if (!in_) throw Error(h_.mraw.string(), "cannot open");
    buf_.resize(static_cast<std::size_t>(h_.frame_bytes()));
    // Known from the header before any frame is read, as the other sources know it on opening
    // (piv lays out its grid from it).
    size_ = {h_.width, h_.height};
    depth_ = h_.bits == 8 || h_.bits == 24 ? CV_8U : CV_16U;
  }

  std::optional<Frame> next() override {
    if (next_ >= h_.frames) return std::nullopt;
    return load(next_++);
  }
  Frame at(long index) override {
    if (index < 0 || index >= h_.frames)
      throw Error::at_frame(
          h_.mraw.string(), index,
          "out of range (the recording holds " + std::to_string(h_.frames) + " frames)");
    return load(index);
  }
  long size() const override { return h_.frames; }
  std::string camera_header() const override {
    return nlohmann::json{{"format", "Photron MRaw"},
                          {"header", h_.header.filename().string()},
                          {"camera", h_.camera},
                          {"record_rate_fps", h_.fps},
                          {"width", h_.width},
                          {"height", h_.height},
                          {"bits", h_.bits},
                          {"effective_bits", h_.effective_bits},
                          {"effective_side", h_.effective_high ? "higher" : "lower"},
                          {"recorded_frames", h_.recorded},
                          {"total_frames", h_.frames},
                          {"start_frame", h_.start_frame}}
        .dump();
  }
  bool random_access() const override { return true; }

 private:
  Frame load(long k) {
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(k * h_.frame_bytes()));
    in_.read(reinterpret_cast<char*>(buf_.data()), static_cast<std::streamsize>(buf_.size()));
    if (in_.gcount() != static_cast<std::streamsize>(buf_.size()))
      throw Error::at_frame(h_.mraw.string(), k, "cannot read: the file ends inside the frame");
    const int w = h_.width, ht = h_.height;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(ht);
    const std::uint8_t* b = buf_.data();
    cv::Mat m;
    switch (h_.bits) {
      case 8:
        m = cv::Mat(ht, w, CV_8U, const_cast<std::uint8_t*>(b)).clone();
        break;
      case 16: {
        m.create(ht, w, CV_16U);
        auto* o = m.ptr<std::uint16_t>();
        for (std::size_t i = 0; i < n; ++i)  // little-endian, whatever the host
          o[i] = static_cast<std::uint16_t>(b[2 * i] | b[2 * i + 1] << 8);
        break;
      }
      case 12: {
        m.create(ht, w, CV_16U);
        auto* o = m.ptr<std::uint16_t>();
        for (std::size_t i = 0; i < n / 2; ++i) {
          const std::uint8_t* t = b + 3 * i;
          o[2 * i] = static_cast<std::uint16_t>(t[0] << 4 | t[1] >> 4);
          o[2 * i + 1] = static_cast<std::uint16_t>((t[1] & 0x0F) << 8 | t[2]);
        }
        break;
      }
      case 24: {
        // Stored as R, G, B (an assumption: no colour recording was at hand to check it).
        const cv::Mat rgb(ht, w, CV_8UC3, const_cast<std::uint8_t*>(b));
        cv::cvtColor(rgb, m, cv::COLOR_RGB2GRAY);
        break;
      }
      default:
        throw Error::at_frame(h_.mraw.string(), k, "unknown bit depth");
    }
    return make_frame(std::move(m), k, h_.mraw.string());
  }

  PhotronHeader h_;
  std::ifstream in_;
  std::vector<std::uint8_t> buf_;
  long next_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_photron(const std::string& file, const FrameSourceOptions& opt) {
  return std::make_unique<PhotronSource>(read_photron_header(file), opt);
}

}  // namespace gd
