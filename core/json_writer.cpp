#include "core/json_writer.hpp"

#include <fstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/output_set.hpp"

namespace gd {

void write_json(const std::filesystem::path& path, nlohmann::json doc, const Provenance& p) {
  AtomicPath out(path, AtomicPath::Kind::File, false, p.outputs.get());
  doc["provenance"] = p.to_json();
  // NaN has no JSON spelling; nlohmann writes null for it, which readers handle.
  write_file_checked(out.partial(), doc.dump(2) + "\n", path.string());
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
