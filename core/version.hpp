#pragma once
#include <string_view>

namespace gd {
// `<project version>+<git describe>`, generated at build time (cmake/version.cmake).
std::string_view version();
}  // namespace gd
