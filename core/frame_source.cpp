#include "core/frame_source.hpp"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/photron_header.hpp"

namespace gd {

namespace fs = std::filesystem;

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
// (camera sequences often start at a large index). %d takes any number of digits, %0Nd exactly N.
// `numbers` gets each file's number less the first's: its frame index, gaps included.
std::vector<std::string> expand_printf(const std::string& pattern, std::vector<long>& numbers) {
  const fs::path pat(pattern);
  const std::string name = pat.filename().string();
  const auto pct = name.find('%');
  auto conv = pct == std::string::npos ? pct : pct + 1;
  std::size_t width = 0;
  const bool zero_padded = conv < name.size() && name[conv] == '0';
  while (conv < name.size() && std::isdigit(static_cast<unsigned char>(name[conv])))
    width = width * 10 + static_cast<std::size_t>(name[conv++] - '0');
  if (pct == std::string::npos || conv >= name.size() ||
      std::string("diu").find(name[conv]) == std::string::npos ||
      name.find('%', conv) != std::string::npos)
    throw Error(pattern, "a sequence pattern takes exactly one integer conversion such as %05d");
  const std::string prefix = name.substr(0, pct), suffix = name.substr(conv + 1);
  const fs::path dir = pat.has_parent_path() ? pat.parent_path() : fs::path(".");
  std::vector<std::pair<long long, std::string>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (!e.is_regular_file() || f.size() <= prefix.size() + suffix.size() ||
        !f.starts_with(prefix) || !f.ends_with(suffix))
      continue;
    const std::string digits = f.substr(prefix.size(), f.size() - prefix.size() - suffix.size());
    if (!std::all_of(digits.begin(), digits.end(),
                     [](unsigned char c) { return std::isdigit(c); }) ||
        (zero_padded && digits.size() != width) || digits.size() > 18)
      continue;
    found.emplace_back(std::stoll(digits), e.path().string());
  }
  if (found.empty()) throw Error(pattern, "empty sequence: no file matches the pattern");
  std::sort(found.begin(), found.end());
  std::vector<std::string> files;
  numbers.clear();
  for (std::size_t i = 0; i < found.size(); ++i) {
    // img01 and img001 under %d: one frame number, two files.
    if (i > 0 && found[i].first == found[i - 1].first)
      throw Error(pattern, "two files have frame number " + std::to_string(found[i].first) + ": " +
                               found[i - 1].second + " and " + found[i].second);
    numbers.push_back(static_cast<long>(found[i].first - found.front().first));
    files.push_back(std::move(found[i].second));
  }
  return files;
}

}  // namespace

std::unique_ptr<FrameSource> open_frames(const std::string& spec, const FrameSourceOptions& opt) {
  if (spec.empty()) throw Error("input", "empty input name");
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return open_image_list(list_directory(spec), spec, opt);
  if (spec.find('%') != std::string::npos && !fs::exists(spec)) {
    std::vector<long> numbers;
    std::vector<std::string> files = expand_printf(spec, numbers);
    return open_image_list(std::move(files), spec, opt, std::move(numbers));
  }
  if (spec.find_first_of("*?[") != std::string::npos && !fs::exists(spec))
    return open_image_list(expand_glob(spec), spec, opt);
  if (!fs::exists(spec, ec)) throw Error(spec, "no such file or folder");
  if (!fs::is_regular_file(spec, ec)) throw Error(spec, "not a regular file");
  if (is_photron_name(spec)) return open_photron(spec, opt);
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
