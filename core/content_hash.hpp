#pragma once
// FNV-1a, 64 bits (Fowler–Noll–Vo): names cache entries by the text of what they depend on and
// identifies a file's contents. Not a security hash: two different texts are told apart, nobody
// is kept from forging one.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace gd {

constexpr std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 14695981039346656037ull;  // the offset basis
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;  // the FNV prime
  }
  return h;
}

// 16 hex digits.
inline std::string fnv1a64_hex(std::string_view s) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(s)));
  return buf;
}

}  // namespace gd
