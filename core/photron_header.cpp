#include "core/photron_header.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <type_traits>

#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

// The .cih's "Key : Value" lines up to the first blank one, keyed in lower case.
std::map<std::string, std::string> read_cih(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (trim(line).empty()) break;
    const auto c = line.find(':');
    if (line[0] == '#' || c == std::string::npos) continue;
    kv.emplace(lower(trim(line.substr(0, c))), trim(line.substr(c + 1)));
  }
  return kv;
}

// The text of the first <tag>…</tag> inside `within` (itself a tag path such as
// "imageDataInfo/resolution"), or nullopt. The .cihx is Photron's fixed XML; its tags repeat in
// different sections (resolution in imageFileInfo and imageDataInfo), hence the path.
std::optional<std::string> xml_value(const std::string& xml, const std::string& path) {
  std::size_t from = 0, to = xml.size();
  std::istringstream parts(path);
  for (std::string tag; std::getline(parts, tag, '/');) {
    const std::string open = "<" + tag + ">", close = "</" + tag + ">";
    const auto a = xml.find(open, from);
    if (a == std::string::npos || a >= to) return std::nullopt;
    const auto b = xml.find(close, a);
    if (b == std::string::npos || b > to) return std::nullopt;
    from = a + open.size();
    to = b;
  }
  return trim(xml.substr(from, to - from));
}

// The header's value `v` of `key` as a T (long or double), all of it, else an Error naming the
// file and the key.
template <typename T>
T parse_value(const std::string& file, const std::string& key, const std::string& v) {
  try {
    std::size_t used = 0;
    const T x = std::is_integral_v<T> ? static_cast<T>(std::stol(v, &used))
                                      : static_cast<T>(std::stod(v, &used));
    if (trim(v.substr(used)).empty()) return x;
  } catch (const std::exception&) {
  }
  throw Error(
      file,
      key + (std::is_integral_v<T> ? ": not a whole number ('" : ": not a number ('") + v + "')");
}

long to_long(const std::string& file, const std::string& key, const std::string& v) {
  return parse_value<long>(file, key, v);
}

double to_double(const std::string& file, const std::string& key, const std::string& v) {
  return parse_value<double>(file, key, v);
}

fs::path header_beside(const fs::path& mraw) {
  for (const char* ext : {".cihx", ".cih", ".CIHX", ".CIH"}) {
    fs::path h = mraw;
    h.replace_extension(ext);
    std::error_code ec;
    if (fs::is_regular_file(h, ec)) return h;
  }
  throw Error(mraw.string(), "no Photron header beside it (" + mraw.stem().string() +
                                 ".cihx or .cih): the frames cannot be read without it");
}

fs::path mraw_beside(const fs::path& header) {
  for (const char* ext : {".mraw", ".MRAW"}) {
    fs::path m = header;
    m.replace_extension(ext);
    std::error_code ec;
    if (fs::is_regular_file(m, ec)) return m;
  }
  throw Error(header.string(), "no " + header.stem().string() + ".mraw beside it");
}

}  // namespace

bool is_photron_name(const fs::path& p) {
  const std::string e = lower(p.extension().string());
  return e == ".cih" || e == ".cihx" || e == ".mraw";
}

PhotronHeader read_photron_header(const fs::path& file) {
  PhotronHeader h;
  const std::string ext = lower(file.extension().string());
  h.header = ext == ".mraw" ? header_beside(file) : file;
  const std::string where = h.header.string();
  std::ifstream in(h.header, std::ios::binary);
  if (!in) throw Error(where, "cannot read the Photron header");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();

  std::string format, colour_type, side;
  const auto begin = text.find("<cih>");
  if (lower(h.header.extension().string()) == ".cihx" || begin != std::string::npos) {
    const auto end = text.find("</cih>");
    if (begin == std::string::npos || end == std::string::npos)
      throw Error(where, "not a Photron .cihx header (no <cih> … </cih>)");
    const std::string xml = text.substr(begin, end - begin);
    auto need = [&](const std::string& path) {
      const auto v = xml_value(xml, path);
      if (!v) throw Error(where, "<" + path + ">: missing from the header");
      return *v;
    };
    h.width = static_cast<int>(to_long(where, "width", need("imageDataInfo/resolution/width")));
    h.height = static_cast<int>(to_long(where, "height", need("imageDataInfo/resolution/height")));
    h.bits = static_cast<int>(to_long(where, "bit", need("imageDataInfo/colorInfo/bit")));
    colour_type = need("imageDataInfo/colorInfo/type");
    h.effective_bits =
        static_cast<int>(to_long(where, "depth", need("imageDataInfo/effectiveBit/depth")));
    side = need("imageDataInfo/effectiveBit/side");
    h.fps = to_double(where, "recordRate", need("recordInfo/recordRate"));
    h.frames = to_long(where, "totalFrame", need("frameInfo/totalFrame"));
    h.recorded = to_long(where, "recordedFrame", need("frameInfo/recordedFrame"));
    h.start_frame = to_long(where, "startFrame", need("frameInfo/startFrame"));
    format = need("imageFileInfo/fileFormat");
    h.camera = xml_value(xml, "deviceInfo/deviceName").value_or("");
  } else {
    const auto kv = read_cih(text);
    if (kv.empty() || text.rfind("#Camera Information Header", 0) != 0)
      throw Error(where, "not a Photron .cih header (no '#Camera Information Header')");
    auto need = [&](const std::string& key) {
      const auto it = kv.find(lower(key));
      if (it == kv.end()) throw Error(where, "'" + key + "': missing from the header");
      return it->second;
    };
    auto have = [&](const std::string& key, const std::string& fallback) {
      const auto it = kv.find(lower(key));
      return it == kv.end() ? fallback : it->second;
    };
    h.width = static_cast<int>(to_long(where, "Image Width", need("Image Width")));
    h.height = static_cast<int>(to_long(where, "Image Height", need("Image Height")));
    h.bits = static_cast<int>(to_long(where, "Color Bit", need("Color Bit")));
    colour_type = have("Color Type", "Mono");
    h.effective_bits = static_cast<int>(
        to_long(where, "EffectiveBit Depth", have("EffectiveBit Depth", std::to_string(h.bits))));
    side = have("EffectiveBit Side", "Lower");
    h.fps = to_double(where, "Record Rate(fps)", need("Record Rate(fps)"));
    h.frames = to_long(where, "Total Frame", need("Total Frame"));
    h.recorded = to_long(where, "Original Total Frame",
                         have("Original Total Frame", std::to_string(h.frames)));
    h.start_frame = to_long(where, "Start Frame", have("Start Frame", "0"));
    format = need("File Format");
    h.camera = have("Camera Type", "");
  }
  if (lower(format) != "mraw")
    throw Error(where, "File Format " + format +
                           ": only MRaw recordings are read (save the "
                           "recording as MRaw in PFV)");
  h.colour = lower(colour_type) == "color" || lower(colour_type) == "colour";
  if (h.width <= 0 || h.height <= 0)
    throw Error(where, "image size " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                           ": must be positive");
  if (h.colour ? h.bits != 24 : (h.bits != 8 && h.bits != 12 && h.bits != 16))
    throw Error(where, "Color Bit " + std::to_string(h.bits) + (h.colour ? " (colour)" : "") +
                           ": unknown bit depth (read: 8, 12 or 16 bit grey, 24-bit colour)");
  if (h.bits == 12 && (static_cast<long long>(h.width) * h.height) % 2 != 0)
    throw Error(where, "12-bit packed frames of an odd pixel count cannot be unpacked");
  if (h.effective_bits <= 0 || h.effective_bits > std::min(h.bits, 16))
    h.effective_bits = std::min(h.bits, 16);
  h.effective_high = lower(side) == "higher";
  if (!(h.fps > 0)) throw Error(where, "record rate " + std::to_string(h.fps) + ": must be > 0");
  if (h.frames <= 0) throw Error(where, "Total Frame " + std::to_string(h.frames) + ": no frames");

  h.mraw = ext == ".mraw" ? file : mraw_beside(h.header);
  std::error_code ec;
  const auto size = static_cast<long long>(fs::file_size(h.mraw, ec));
  if (ec) throw Error(h.mraw.string(), "cannot read: " + ec.message());
  const long long want = h.frame_bytes() * h.frames;
  if (size < want)
    throw Error(h.mraw.string(), "truncated: the header (" + h.header.filename().string() +
                                     ") says " + std::to_string(h.frames) + " frames of " +
                                     std::to_string(h.frame_bytes()) + " bytes (" +
                                     std::to_string(want) + "), the file holds " +
                                     std::to_string(size) + " (" +
                                     std::to_string(size / h.frame_bytes()) + " whole frames)");
  if (size > want)
    throw Error(h.mraw.string(), "the header (" + h.header.filename().string() + ") says " +
                                     std::to_string(h.frames) + " frames of " +
                                     std::to_string(h.frame_bytes()) + " bytes (" +
                                     std::to_string(want) + "), but the file holds " +
                                     std::to_string(size) + ": header and frames disagree");
  return h;
}

}  // namespace gd
