#pragma once
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/provenance.hpp"

namespace gd {

// Writes `doc` with a "provenance" member added, atomically (pretty-printed, 2 spaces).
void write_json(const std::filesystem::path& path, nlohmann::json doc,
                const Provenance& provenance);

// Reads a JSON file; errors name the file and the parse position.
nlohmann::json read_json(const std::filesystem::path& path);

}  // namespace gd
