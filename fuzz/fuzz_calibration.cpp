// libFuzzer target: the calibration TOML reader (core/calibration.hpp, --calibration FILE).
#include <cstdint>

#include <nlohmann/json.hpp>

#include "core/calibration.hpp"
#include "core/error.hpp"
#include "fuzz/fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gd::fuzz::InputFile file(".toml");
  try {
    const gd::Calibration c = gd::Calibration::from_toml(file.write(data, size).string());
    c.validate("fuzz");
    (void)c.summary();
    (void)c.to_json();
  } catch (const gd::Error&) {
  }
  return 0;
}
