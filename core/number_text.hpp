#pragma once
// Numbers as text, the same way in every output (CSV, TOML sidecars, reports, messages).
#include <string>

namespace gd {

// Shortest text that reads back to the same double (integers without a decimal point, NaN as nan).
std::string format_number(double v);
// Fixed-point text with `digits` decimals ("3.14"), for messages and reports.
std::string format_fixed(double v, int digits);

}  // namespace gd
