// json_text.hpp: numbers and strings as the JSON and CSV outputs write them, and numbers read
// back from command-line and CSV text (host side).
#pragma once
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace spoutflow::json {

// 9 significant digits (a float's round trip; a double's results are not more precise than
// their statistics); null for a non-finite value (JSON has no inf or NaN).
inline std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A JSON string literal: quotes, backslashes and control characters escaped.
inline std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// The shortest decimal that reads back as v, so that a value is repeated as a user would type it
// (0.02, not 0.0200000000000000004).
inline std::string shortest(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// A whole text as one finite number (strtod: "0.5", "-1e-3"); false for "", "0.5x", "inf", "nan".
inline bool read_number(const std::string& text, double& v) {
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(v);
}

}  // namespace spoutflow::json
