// landmarks.json and iBUG .pts: readers and writers (see docs/scan-format.md).
#include "model/scan/landmarks.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"

namespace hf {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

LandmarkSet parse_landmarks_json(std::string_view text, const fs::path& name) {
  const json j = detail::parse_json(text, name);
  if (!j.is_object())
    throw parse_error(
        name, 0, "expected a JSON object with \"landmarks\": [...]; see the scan folder format");
  LandmarkSet set;
  if (auto it = j.find("image_size"); it != j.end()) {
    if (!it->is_array() || it->size() != 2)
      throw parse_error(name, 0, "field 'image_size' must be [width, height]; fix the file");
    int wh[2];
    for (int k = 0; k < 2; ++k) {
      double v = detail::finite_number((*it)[k], name, k == 0 ? "image_size[0]" : "image_size[1]");
      if (v < 1 || v > 1 << 20 || v != std::floor(v))
        throw parse_error(
            name, 0,
            "field 'image_size' must hold two positive whole numbers of pixels; fix the file");
      wh[k] = static_cast<int>(v);
    }
    set.image_width = wh[0];
    set.image_height = wh[1];
  }
  auto it = j.find("landmarks");
  if (it == j.end() || !it->is_array())
    throw parse_error(name, 0,
                      "field 'landmarks' is missing or not a list; see the scan folder format");
  std::set<std::string> seen;
  for (size_t i = 0; i < it->size(); ++i) {
    const json& l = (*it)[i];
    const std::string where = "landmarks[" + std::to_string(i) + "]";
    if (!l.is_object())
      throw parse_error(name, 0,
                        where + " must be an object {\"name\", \"x\", \"y\"}; fix the file");
    auto n = l.find("name");
    if (n == l.end() || !n->is_string() || n->get<std::string>().empty())
      throw parse_error(name, 0, where + " needs a non-empty \"name\" string; fix the file");
    Landmark lm;
    lm.name = n->get<std::string>();
    const std::string label = where + " ('" + lm.name + "')";
    for (const char* key : {"x", "y"})
      if (!l.contains(key))
        throw parse_error(name, 0, label + " has no \"" + key + "\"; fix the file");
    const double x = detail::finite_number(l["x"], name, label + ".x");
    const double y = detail::finite_number(l["y"], name, label + ".y");
    if (std::abs(x) > 1e9 || std::abs(y) > 1e9)
      throw parse_error(name, 0, label + " lies far off any image; fix the file");
    lm.px = {static_cast<float>(x), static_cast<float>(y)};
    if (!seen.insert(lm.name).second)
      throw parse_error(name, 0,
                        label + ": the name is used twice; give every landmark its own name");
    set.landmarks.push_back(std::move(lm));
  }
  if (set.image_width > 0) check_landmarks_on_image(set, set.image_width, set.image_height, name);
  return set;
}

LandmarkSet parse_pts(std::string_view text, const fs::path& name) {
  // Lines: "version: 1", "n_points: N", "{", N lines "x y", "}". Blank lines allowed.
  LandmarkSet set;
  long line = 0;
  size_t pos = 0;
  long n_points = -1;
  enum { kHeader, kPoints, kDone } state = kHeader;
  auto fail = [&](const std::string& problem) -> Error { return parse_error(name, line, problem); };
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view l = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line;
    while (!l.empty() && std::isspace(static_cast<unsigned char>(l.back()))) l.remove_suffix(1);
    while (!l.empty() && std::isspace(static_cast<unsigned char>(l.front()))) l.remove_prefix(1);
    if (l.empty()) {
      if (pos > text.size()) break;
      continue;
    }
    if (state == kDone) throw fail("unexpected text after the closing '}'; remove it");
    if (state == kHeader) {
      if (l == "{") {
        if (n_points < 0) throw fail("'{' before 'n_points: N'; add the point count");
        state = kPoints;
      } else if (l.rfind("version:", 0) == 0) {
        // Any version is read the same way.
      } else if (l.rfind("n_points:", 0) == 0) {
        std::string_view v = l.substr(9);
        while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front())))
          v.remove_prefix(1);
        long n = -1;
        auto r = std::from_chars(v.data(), v.data() + v.size(), n);
        if (r.ec != std::errc() || r.ptr != v.data() + v.size() || n < 0 || n > 100000)
          throw fail("n_points must be a whole number; fix the line");
        n_points = n;
      } else {
        throw fail("expected 'version: 1', 'n_points: N' or '{'; this is not an iBUG .pts file");
      }
      continue;
    }
    // kPoints
    if (l == "}") {
      if (static_cast<long>(set.landmarks.size()) != n_points)
        throw fail("the file lists " + std::to_string(set.landmarks.size()) +
                   " points but n_points says " + std::to_string(n_points) + "; fix the count");
      state = kDone;
      continue;
    }
    float xy[2];
    const char* p = l.data();
    const char* e = l.data() + l.size();
    for (int k = 0; k < 2; ++k) {
      while (p < e && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (p < e && *p == '+') ++p;
      auto r = std::from_chars(p, e, xy[k]);
      if (r.ec != std::errc() || (r.ptr < e && !std::isspace(static_cast<unsigned char>(*r.ptr))) ||
          !std::isfinite(xy[k]))
        throw fail("point " + std::to_string(set.landmarks.size() + 1) +
                   " must be two finite numbers 'x y'; fix the line");
      p = r.ptr;
    }
    while (p < e && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p != e) throw fail("point line has more than two numbers; fix the line");
    if (static_cast<long>(set.landmarks.size()) >= n_points)
      throw fail("more points than n_points (" + std::to_string(n_points) + "); fix the count");
    set.landmarks.push_back({"p" + std::to_string(set.landmarks.size() + 1), {xy[0], xy[1]}});
  }
  if (state != kDone)
    throw parse_error(name, line,
                      "the file ends before the closing '}' (truncated?); complete the file");
  return set;
}

LandmarkSet read_landmarks(const fs::path& path) {
  const std::string text = read_file(path);
  if (lower_ext(path) == ".pts") return parse_pts(text, path);
  return parse_landmarks_json(text, path);
}

void check_landmarks_on_image(const LandmarkSet& set, int width, int height, const fs::path& name) {
  for (size_t i = 0; i < set.landmarks.size(); ++i) {
    const Landmark& l = set.landmarks[i];
    if (!(l.px.x() >= 0 && l.px.x() <= width && l.px.y() >= 0 && l.px.y() <= height))
      throw parse_error(name, 0,
                        "landmark " + std::to_string(i + 1) + " ('" + l.name + "') at (" +
                            std::to_string(l.px.x()) + ", " + std::to_string(l.px.y()) +
                            ") px lies off the " + std::to_string(width) + " x " +
                            std::to_string(height) +
                            " texture; move it onto the first frame's texture");
  }
}

void write_landmarks_json(const fs::path& path, const LandmarkSet& set) {
  json j = json::object();
  if (set.image_width > 0) j["image_size"] = {set.image_width, set.image_height};
  json list = json::array();
  for (const Landmark& l : set.landmarks)
    list.push_back({{"name", l.name},
                    {"x", detail::json_float(l.px.x())},
                    {"y", detail::json_float(l.px.y())}});
  j["landmarks"] = std::move(list);
  write_file_atomic(path, j.dump(2) + "\n");
}

void write_pts(const fs::path& path, const LandmarkSet& set) {
  std::string s = "version: 1\nn_points: " + std::to_string(set.landmarks.size()) + "\n{\n";
  char buf[64];
  for (const Landmark& l : set.landmarks) {
    char* p = std::to_chars(buf, buf + 30, l.px.x()).ptr;
    *p++ = ' ';
    p = std::to_chars(p, buf + 62, l.px.y()).ptr;
    *p++ = '\n';
    s.append(buf, p);
  }
  s += "}\n";
  write_file_atomic(path, s);
}

}  // namespace hf
