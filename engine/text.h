#pragma once
// Quoting text for the formats swarmex writes.

#include <cstdio>
#include <string>

namespace swarmex {

/// A double-quoted string valid both as a TOML basic string and as JSON:
/// quotes and backslashes escaped, control characters as \uXXXX.
[[nodiscard]] inline std::string quote_text(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace swarmex
