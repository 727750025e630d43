#pragma once
// Text for the formats swarmex writes and the lines it prints.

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

/// A real-time factor as the summary lines print it: whole from 10 up, with
/// two decimals below (a run at 0.31x real time reads "0.31", not "0").
[[nodiscard]] inline std::string real_time_text(double factor) {
  char buf[32];
  std::snprintf(buf, sizeof buf, factor < 10 ? "%.2f" : "%.0f", factor);
  return buf;
}

}  // namespace swarmex
