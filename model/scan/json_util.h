#pragma once
// Internal helpers of the scan readers for JSON files: parsing with errors
// that name the file, line and column, checked field access, and compact
// exact output of floats.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "model/core/error.h"

namespace hf::detail {

// Parses JSON text; a syntax error becomes "FILE:LINE: ... (column C)".
inline nlohmann::json parse_json(std::string_view text, const std::filesystem::path& name) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based offset of the character where parsing failed.
    size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    long line = 1;
    size_t line_start = 0;
    for (size_t i = 0; i < at; ++i)
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    std::string what = e.what();
    // nlohmann's text: "[json.exception.parse_error.101] parse error at line 1, column 2: syntax
    // error while parsing value - invalid literal; last read: '...'": keep what follows ": ".
    if (auto k = what.find(": "); k != std::string::npos) what = what.substr(k + 2);
    throw parse_error(name, line,
                      "invalid JSON at column " + std::to_string(at - line_start + 1) + " (" + what +
                          "); fix the file");
  } catch (const nlohmann::json::exception& e) {
    // Found by fuzzing: a number too large for a double ("1e999") is an out_of_range
    // error, not a parse_error, and carries no position. The message quotes the
    // number: find its line.
    std::string what = e.what();
    long line = 0;
    if (auto q = what.find('\''); q != std::string::npos) {
      auto q2 = what.find('\'', q + 1);
      if (q2 != std::string::npos && q2 > q + 1) {
        const std::string number = what.substr(q + 1, q2 - q - 1);
        if (auto at = text.find(number); at != std::string_view::npos)
          line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
      }
    }
    if (auto k = what.find("] "); k != std::string::npos) what = what.substr(k + 2);
    throw parse_error(name, line, "invalid JSON (" + what + "); fix the file");
  }
}

// A float as the double nearest its shortest decimal text, so that JSON shows
// "12.3456" rather than "12.345600128173828" and still reads back exactly.
inline double json_float(float x) {
  if (!std::isfinite(x)) return 0.0;  // callers write only finite values
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

// Where a field lives, for messages: "cylinder.y_range", "landmarks[3].x".
inline std::string field_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// A finite number (integer or float JSON value); throws naming the field.
inline double finite_number(const nlohmann::json& j, const std::filesystem::path& name,
                            const std::string& field) {
  if (!j.is_number())
    throw parse_error(name, 0,
                      "field '" + field + "' must be a number, found " + std::string(j.type_name()) +
                          "; fix the file");
  double v = j.get<double>();
  if (!std::isfinite(v))
    throw parse_error(name, 0, "field '" + field + "' must be a finite number; fix the file");
  return v;
}

}  // namespace hf::detail
