// libFuzzer target: the scenario TOML reader (sim/scene/scenario.hpp). Any input must give a
// Scenario or a gd::Error naming file and key; nothing else may escape, crash or hang.
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "sim/scene/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gd::sim::Scenario sc = gd::sim::parse_scenario(text, "fuzz.toml");
    // What `sim check` and `sim run` derive from it must be computable too.
    (void)sc.materials();
    (void)sc.dem_settings();
    (void)sc.walls();
  } catch (const gd::Error&) {
  }
  return 0;
}
