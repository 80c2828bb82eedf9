#include "core/frame_source.hpp"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <regex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

Frame FrameSource::make_frame(cv::Mat m, long index, const std::string& file) {
  if (m.empty())
    throw Error::at_frame(file, index, "cannot decode: unreadable, corrupt or truncated");
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw Error::at_frame(file, index, "unsupported pixel depth (need 8- or 16-bit)");
  if (m.channels() == 3) {
    cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  } else if (m.channels() != 1) {
    throw Error::at_frame(file, index, "unsupported channel count " + std::to_string(m.channels()));
  }
  if (depth_ < 0) {
    depth_ = m.depth();
    size_ = m.size();
  } else if (m.size() != size_) {
    throw Error::at_frame(file, index,
                          "frame size " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                              " differs from the first frame's " + std::to_string(size_.width) +
                              "x" + std::to_string(size_.height));
  } else if (m.depth() != depth_) {
    throw Error::at_frame(file, index, "bit depth differs from the first frame's");
  }
  Frame f;
  f.image = m;
  f.index = index;
  if (fps_ > 0) f.time_s = static_cast<double>(index) / fps_;
  return f;
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && a[i2] == '0') ++i2;
      while (j2 < b.size() && b[j2] == '0') ++j2;
      std::size_t ie = i2, je = j2;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      if (ie - i2 != je - j2) return ie - i2 < je - j2;
      if (int c = a.compare(i2, ie - i2, b, j2, je - j2); c != 0) return c < 0;
      if ((ie - i) != (je - j)) return (ie - i) < (je - j);  // fewer leading zeros first
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool is_image_file_name(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  static constexpr const char* kExt[] = {".png", ".tif", ".tiff", ".bmp", ".jpg", ".jpeg",
                                         ".pgm", ".ppm", ".pnm",  ".pbm", ".jp2", ".webp"};
  return std::any_of(std::begin(kExt), std::end(kExt), [&](const char* e) { return ext == e; });
}

namespace {

bool is_tiff(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".tif" || ext == ".tiff";
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end(), natural_less);
  return v;
}

std::vector<std::string> list_directory(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_image_file_name(e.path().string()) &&
        e.path().filename().string().front() != '.')
      files.push_back(e.path().string());
  if (files.empty())
    throw Error(dir, "empty sequence: no image files (png, tif, bmp, jpg, pgm) in folder");
  return sorted(std::move(files));
}

std::vector<std::string> expand_glob(const std::string& pattern) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i)
      if (fs::is_regular_file(g.gl_pathv[i])) files.emplace_back(g.gl_pathv[i]);
  globfree(&g);
  if (files.empty()) throw Error(pattern, "empty sequence: the pattern matches no files");
  return sorted(std::move(files));
}

// printf patterns (frame_%05d.png): every file in the pattern's folder whose name matches,
// with the digits read as the frame number, in numeric order — whatever the first number is
// (camera sequences often start at a large index).
std::vector<std::string> expand_printf(const std::string& pattern) {
  const fs::path pat(pattern);
  const std::string name = pat.filename().string();
  static const std::regex conversion(R"(%(0?)(\d*)[dilu])");
  std::smatch m;
  if (!std::regex_search(name, m, conversion) || m.suffix().str().find('%') != std::string::npos ||
      m.prefix().str().find('%') != std::string::npos)
    throw Error(pattern, "a sequence pattern takes exactly one integer conversion such as %05d");
  auto escape = [](const std::string& t) {
    static const std::regex special(R"([.^$|()\[\]{}*+?\\])");
    return std::regex_replace(t, special, R"(\$&)");
  };
  const std::string digits =
      m[1].length() && m[2].length() ? "(\\d{" + m[2].str() + "})" : "(\\d+)";
  const std::regex file_re(escape(m.prefix().str()) + digits + escape(m.suffix().str()));
  const fs::path dir = pat.has_parent_path() ? pat.parent_path() : fs::path(".");
  std::vector<std::pair<long long, std::string>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string fname = e.path().filename().string();
    std::smatch fm;
    if (e.is_regular_file() && std::regex_match(fname, fm, file_re))
      found.emplace_back(std::stoll(fm[1].str()), e.path().string());
  }
  if (found.empty()) throw Error(pattern, "empty sequence: no file matches the pattern");
  std::sort(found.begin(), found.end());
  std::vector<std::string> files;
  for (auto& f : found) files.push_back(std::move(f.second));
  return files;
}

}  // namespace

std::unique_ptr<FrameSource> open_frames(const std::string& spec, const FrameSourceOptions& opt) {
  if (spec.empty()) throw Error("input", "empty input name");
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return open_image_list(list_directory(spec), spec, opt);
  if (spec.find('%') != std::string::npos && !fs::exists(spec))
    return open_image_list(expand_printf(spec), spec, opt);
  if (spec.find_first_of("*?[") != std::string::npos && !fs::exists(spec))
    return open_image_list(expand_glob(spec), spec, opt);
  if (!fs::exists(spec, ec)) throw Error(spec, "no such file or folder");
  if (!fs::is_regular_file(spec, ec)) throw Error(spec, "not a regular file");
  // A TIFF is a stack when it has several pages; the stack source validates the chain.
  if (is_tiff(spec)) return open_tiff_stack(spec, opt);
  if (is_image_file_name(spec)) return open_image_list({spec}, spec, opt);
  return open_video(spec, opt);
}

std::unique_ptr<FrameSource> open_frames(const std::vector<std::string>& specs,
                                         const FrameSourceOptions& opt) {
  if (specs.empty()) throw Error("input", "no input given");
  if (specs.size() == 1) return open_frames(specs.front(), opt);
  for (const auto& s : specs) {
    if (!fs::exists(s)) throw Error(s, "no such file");
    if (!is_image_file_name(s))
      throw Error(s, "several inputs are read as one image sequence; this is not an image file");
  }
  return open_image_list(specs, specs.front() + " (+" + std::to_string(specs.size() - 1) + ")",
                         opt);
}

}  // namespace gd
