#include "core/json_writer.hpp"

#include <fstream>

#include "core/atomic_path.hpp"
#include "core/error.hpp"

namespace gd {

void write_json(const std::filesystem::path& path, nlohmann::json doc, const Provenance& p) {
  AtomicPath out(path);
  doc["provenance"] = p.to_json();
  {
    std::ofstream f(out.partial());
    if (!f) throw Error(path.string(), "cannot open for writing");
    // NaN has no JSON spelling; nlohmann writes null for it, which readers handle.
    f << doc.dump(2) << '\n';
    if (!f) throw Error(path.string(), "write failed");
  }
  out.commit();
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw Error(path.string(), "cannot open");
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path.string(), std::string("invalid JSON: ") + e.what());
  }
}

}  // namespace gd
