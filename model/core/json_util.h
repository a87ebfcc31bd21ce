#pragma once
// The JSON readers' shared helpers: parsing with errors that name the file,
// line and column; checked field access; compact exact output of floats; and
// StrictJson, the strict reading of a document (unknown keys are errors and
// every message names the file and the key path) used by the keyframe file
// and the parameter track.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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
                      "invalid JSON at column " + std::to_string(at - line_start + 1) + " (" +
                          what + "); fix the file");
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
          line = 1 + static_cast<long>(
                         std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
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
                      "field '" + field + "' must be a number, found " +
                          std::string(j.type_name()) + "; fix the file");
  double v = j.get<double>();
  if (!std::isfinite(v))
    throw parse_error(name, 0, "field '" + field + "' must be a finite number; fix the file");
  return v;
}

// Strict reading of one JSON document. Every check names the file and the
// key path of the value ("k.json: curves[0].keys[2][0]: expected a number"),
// and no nlohmann exception escapes: a value of the wrong type is an Error.
class StrictJson {
 public:
  // `hint` (optional) ends every message: what the user can do about it.
  explicit StrictJson(std::filesystem::path file, std::string hint = {})
      : file_(std::move(file)), hint_(std::move(hint)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(file_.string() + ": " + (where.empty() ? "" : where + ": ") + what +
                (hint_.empty() ? "" : "; " + hint_));
  }

  // o[key], which must be there.
  const nlohmann::json& member(const nlohmann::json& o, const char* key,
                               const std::string& where) const {
    const auto it = o.find(key);
    if (it == o.end()) fail(where, std::string("missing key \"") + key + "\"");
    return *it;
  }
  const nlohmann::json& object(const nlohmann::json& v, const std::string& where) const {
    if (!v.is_object()) fail(where, "expected an object");
    return v;
  }
  const nlohmann::json& array(const nlohmann::json& v, const std::string& where) const {
    if (!v.is_array()) fail(where, "expected an array");
    return v;
  }
  // An integer in [lo, hi].
  int integer(const nlohmann::json& v, const std::string& where, long lo, long hi) const {
    if (!v.is_number_integer()) fail(where, "expected an integer");
    const long long x =
        v.is_number_unsigned()
            ? static_cast<long long>(std::min<std::uint64_t>(v.get<std::uint64_t>(), INT64_MAX))
            : v.get<long long>();
    if (x < lo || x > hi)
      fail(where, std::to_string(x) + " is out of range [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
    return static_cast<int>(x);
  }

  // The document, which must be a JSON object.
  nlohmann::json parse_object(std::string_view text) const {
    nlohmann::json j = parse_json(text, file_);
    if (!j.is_object()) fail("", "expected a JSON object");
    return j;
  }

  // Fails on the first key of object o not in allowed.
  void only_keys(const nlohmann::json& o, std::initializer_list<std::string_view> allowed,
                 const std::string& where) const {
    for (auto it = o.begin(); it != o.end(); ++it) {
      bool known = false;
      for (std::string_view a : allowed) known = known || it.key() == a;
      if (!known) fail(field_path(where, it.key()), "unknown key \"" + it.key() + "\"");
    }
  }

  // True when o[key] is the string want; absent or of another type: false.
  static bool is_string(const nlohmann::json& o, const char* key, std::string_view want) {
    const auto it = o.find(key);
    return it != o.end() && it->is_string() && it->get_ref<const std::string&>() == want;
  }

  std::string string(const nlohmann::json& v, const std::string& where) const {
    if (!v.is_string()) fail(where, "expected a string, found " + std::string(v.type_name()));
    return v.get<std::string>();
  }

  double number(const nlohmann::json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a number, found " + std::string(v.type_name()));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(where, "expected a finite number");
    return x;
  }

  // An array of numbers; of exactly n of them unless n is 0.
  std::vector<double> numbers(const nlohmann::json& v, size_t n, const std::string& where) const {
    if (!v.is_array() || (n && v.size() != n))
      fail(where, n ? "expected an array of " + std::to_string(n) + " numbers"
                    : "expected an array of numbers");
    std::vector<double> out;
    out.reserve(v.size());
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(number(v[i], where + "[" + std::to_string(i) + "]"));
    return out;
  }

  // An integer in [0, max].
  int index(const nlohmann::json& v, const std::string& where, long long max = 100000) const {
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > max)
      fail(where, "expected a 0-based index (an integer from 0 to " + std::to_string(max) + ")");
    return static_cast<int>(v.get<long long>());
  }

  // The document's "version", which must be the integer `version`.
  void version(const nlohmann::json& o, int version) const {
    const auto it = o.find("version");
    if (it == o.end() || !it->is_number_integer() || it->get<long long>() != version)
      fail("version", "this reader reads version " + std::to_string(version));
  }

 private:
  std::filesystem::path file_;
  std::string hint_;
};

}  // namespace hf::detail
