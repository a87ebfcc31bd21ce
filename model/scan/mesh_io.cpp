// Hand-written OBJ and PLY readers and writers. Strict: every malformed input
// throws hf::Error "FILE:LINE: problem; what to do" (PLY binary bodies name
// the element instead of a line). Numbers are parsed with std::from_chars.
#include "model/scan/mesh_io.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf {
namespace fs = std::filesystem;

namespace {

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r';
}

inline const char* skip_space(const char* p, const char* e) {
  while (p < e && is_space(*p)) ++p;
  return p;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Shows a short piece of the offending text in messages.
std::string snippet(const char* p, const char* e) {
  const char* q = p;
  while (q < e && !is_space(*q) && q - p < 24) ++q;
  if (p == e) return "end of line";
  if (q == p) return "a space";
  std::string s(1, '\'');
  s.append(p, q);
  s += '\'';
  return s;
}

// ---------------------------------------------------------------- OBJ

std::string plural(const char* what) {
  return std::strcmp(what, "vertex") == 0 ? "vertices" : std::string(what) + "s";
}

// Rows appended to an Eigen matrix with spare capacity, so that a file whose
// counts were guessed right ends up in its final storage with no copy.
template <typename Mat>
class RowBuffer {
 public:
  using Scalar = typename Mat::Scalar;
  void reserve(Eigen::Index rows) {
    if (rows > m_.rows()) m_.conservativeResize(rows, Eigen::NoChange);
  }
  Scalar* append() {
    if (n_ == m_.rows()) m_.conservativeResize(std::max<Eigen::Index>(64, 2 * n_), Eigen::NoChange);
    return m_.data() + (n_++) * Mat::ColsAtCompileTime;
  }
  Eigen::Index size() const { return n_; }
  Mat take() {
    if (m_.rows() != n_) m_.conservativeResize(n_, Eigen::NoChange);
    return std::move(m_);
  }

 private:
  Mat m_;
  Eigen::Index n_ = 0;
};

class ObjParser {
 public:
  ObjParser(std::string_view text, const fs::path& name) : text_(text), name_(name) {}

  ObjResult run() {
    const char* p = text_.data();
    const char* const end = p + text_.size();
    precount(p, end);
    while (p < end) {
      ++line_;
      const char* eol =
          static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
      if (!eol) eol = end;
      parse_line(p, eol);
      p = eol + 1;
    }
    return finish();
  }

 private:
  // Counts v, vt and f lines, so that the storage is allocated once (page faults of
  // growing buffers cost more than this pass). Triangles are guessed as one per f line.
  void precount(const char* p, const char* const end) {
    Eigen::Index nv = 0, nt = 0, nf = 0;
    while (p < end) {
      p = skip_space(p, end);
      if (end - p >= 2 && p[0] == 'v') {
        if (is_space(p[1]))
          ++nv;
        else if (p[1] == 't' && end - p >= 3 && is_space(p[2]))
          ++nt;
      } else if (end - p >= 2 && p[0] == 'f' && is_space(p[1])) {
        ++nf;
      }
      const char* eol =
          static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
      if (!eol) break;
      p = eol + 1;
    }
    pos_.reserve(nv);
    uv_.reserve(nt);
    tri_v_.reserve(nf);
    faces_guess_ = nf;
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw parse_error(name_, line_, problem);
  }

  void parse_line(const char* p, const char* e) {
    p = skip_space(p, e);
    if (p == e || *p == '#') return;
    const char* k = p;
    while (p < e && !is_space(*p)) ++p;
    const size_t klen = static_cast<size_t>(p - k);
    if (klen == 1 && k[0] == 'v') {
      parse_vertex(p, e);
    } else if (klen == 2 && k[0] == 'v' && k[1] == 't') {
      parse_texcoord(p, e);
    } else if (klen == 1 && k[0] == 'f') {
      parse_face(p, e);
    } else if (klen == 2 && k[0] == 'v' && k[1] == 'n') {
      // Normals are not used, but counted so that v//vn and v/vt/vn references can be checked.
      float n[3];
      for (int i = 0; i < 3; ++i) p = number(p, e, n[i], "vn (normal)", i, 3);
      trailing(p, e, "vn");
      ++num_normals_;
    } else if (klen == 6 && std::memcmp(k, "mtllib", 6) == 0) {
      p = skip_space(p, e);
      const char* q = e;
      while (q > p && is_space(q[-1])) --q;
      if (p == q) fail("mtllib names no file; add the .mtl file name or remove the line");
      if (mtllib_.empty()) mtllib_.assign(p, q);
    }
    // Everything else (g, o, s, usemtl, l, p, vp, cstype, ...) does not matter for a scan frame.
  }

  // Parses one float at p (after spaces). `what` and `i`/`n` describe it in errors.
  const char* number(const char* p, const char* e, float& out, const char* what, int i,
                     int n) const {
    p = skip_space(p, e);
    if (p == e)
      fail(std::string(what) + " has " + std::to_string(i) + " numbers where " + std::to_string(n) +
           " are needed (a truncated line?); complete or remove the line");
    const char* s = p;
    if (*s == '+') ++s;  // from_chars does not take a leading '+'
    auto [q, ec] = std::from_chars(s, e, out);
    if (ec == std::errc::result_out_of_range)
      fail(std::string(what) + ": number " + snippet(p, e) +
           " is out of range for a float; fix the coordinates");
    if (ec != std::errc() || (q < e && !is_space(*q)))
      fail(std::string(what) + ": expected a number, found " + snippet(p, e) +
           "; fix or re-export the mesh");
    if (!std::isfinite(out))
      fail(std::string(what) + ": coordinate " + snippet(p, e) +
           " is not a finite number (NaN or infinity); re-export the mesh or remove the vertex");
    return q;
  }

  void trailing(const char* p, const char* e, const char* what) const {
    p = skip_space(p, e);
    if (p != e && *p != '#')
      fail(std::string(what) + " line has unexpected text " + snippet(p, e) + "; fix the line");
  }

  void parse_vertex(const char* p, const char* e) {
    float x, y, z;
    p = number(p, e, x, "v (vertex)", 0, 3);
    p = number(p, e, y, "v (vertex)", 1, 3);
    p = number(p, e, z, "v (vertex)", 2, 3);
    // Optional w or r g b (vertex colours): check they are numbers, then ignore them.
    for (int extra = 0; extra < 4; ++extra) {
      const char* q = skip_space(p, e);
      if (q == e || *q == '#') break;
      float ignored;
      p = number(q, e, ignored, "v (vertex)", 3 + extra, 3);
    }
    trailing(p, e, "v");
    if (pos_.size() >= std::numeric_limits<int>::max()) fail("too many vertices for one mesh");
    float* row = pos_.append();
    row[0] = x;
    row[1] = y;
    row[2] = z;
  }

  void parse_texcoord(const char* p, const char* e) {
    float u, v;
    p = number(p, e, u, "vt (texture coordinate)", 0, 2);
    p = number(p, e, v, "vt (texture coordinate)", 1, 2);
    const char* q = skip_space(p, e);
    if (q < e && *q != '#') {
      float w;
      p = number(q, e, w, "vt (texture coordinate)", 2, 2);
    }
    trailing(p, e, "vt");
    if (uv_.size() >= std::numeric_limits<int>::max()) fail("too many texture coordinates");
    float* row = uv_.append();
    row[0] = u;
    row[1] = v;
  }

  // One OBJ index at p; returns the 0-based index into a list of `count` items.
  const char* index(const char* p, const char* e, size_t count, const char* what, int corner,
                    int& out) const {
    bool neg = false;
    const char* s = p;
    if (p < e && (*p == '-' || *p == '+')) neg = (*p++ == '-');
    long long v = 0;
    const char* d = p;
    while (p < e && *p >= '0' && *p <= '9') {
      if (v < 100000000000LL) v = v * 10 + (*p - '0');
      ++p;
    }
    if (p == d)
      fail("face corner " + std::to_string(corner + 1) + ": expected a " + what + " index, found " +
           snippet(s, e) + "; fix or re-export the mesh");
    if (v == 0)
      fail("face corner " + std::to_string(corner + 1) + ": " + what +
           " index 0 (OBJ indices start at 1); fix or re-export the mesh");
    long long idx = neg ? static_cast<long long>(count) - v : v - 1;
    if (idx < 0 || idx >= static_cast<long long>(count))
      fail("face corner " + std::to_string(corner + 1) + " refers to " + what + " " +
           (neg ? "-" : "") + std::to_string(v) + " but only " + std::to_string(count) + " " +
           (count == 1 ? std::string(what) + " is" : plural(what) + " are") +
           " defined before this line; fix the index or re-export the mesh");
    out = static_cast<int>(idx);
    return p;
  }

  void parse_face(const char* p, const char* e) {
    corners_v_.clear();
    corners_t_.clear();
    const size_t nv = static_cast<size_t>(pos_.size()), nt = static_cast<size_t>(uv_.size());
    int face_vt = -1;  // -1 unknown, 0 no vt, 1 vt
    int corner = 0;
    for (;; ++corner) {
      p = skip_space(p, e);
      if (p == e || *p == '#') break;
      int vi, ti = -1, ni;
      p = index(p, e, nv, "vertex", corner, vi);
      if (p < e && *p == '/') {
        ++p;
        if (p < e && *p == '/') {
          ++p;
          p = index(p, e, num_normals_, "normal", corner, ni);
        } else {
          p = index(p, e, nt, "texture coordinate", corner, ti);
          if (p < e && *p == '/') {
            ++p;
            p = index(p, e, num_normals_, "normal", corner, ni);
          }
        }
      }
      if (p < e && !is_space(*p) && *p != '#')
        fail("face corner " + std::to_string(corner + 1) + ": unexpected text " + snippet(p, e) +
             "; corners are v, v/vt, v//vn or v/vt/vn");
      const int has_vt = ti >= 0 ? 1 : 0;
      if (face_vt < 0) {
        face_vt = has_vt;
      } else if (face_vt != has_vt) {
        fail("face mixes corners with and without texture coordinates (corner " +
             std::to_string(corner + 1) + "); give every corner a v/vt reference");
      }
      corners_v_.push_back(vi);
      if (has_vt) corners_t_.push_back(ti);
    }
    if (corner < 3)
      fail("face has " + std::to_string(corner) + " corner" + (corner == 1 ? "" : "s") +
           ", at least 3 are needed (a truncated line?); fix or remove the face");
    if (faces_vt_ < 0) {
      faces_vt_ = face_vt;
      first_face_line_ = line_;
      if (face_vt) tri_t_.reserve(faces_guess_);
    } else if (faces_vt_ != face_vt) {
      fail(std::string("this face ") + (face_vt ? "has" : "has no") +
           " texture coordinates but the face on line " + std::to_string(first_face_line_) +
           (faces_vt_ ? " has them" : " has none") + "; give every face v/vt references (or none)");
    }
    // Fan triangulation of a convex polygon.
    for (int i = 1; i + 1 < corner; ++i) {
      int* f = tri_v_.append();
      f[0] = corners_v_[0];
      f[1] = corners_v_[i];
      f[2] = corners_v_[i + 1];
      if (face_vt) {
        int* t = tri_t_.append();
        t[0] = corners_t_[0];
        t[1] = corners_t_[i];
        t[2] = corners_t_[i + 1];
      }
    }
  }

  ObjResult finish() {
    ObjResult r;
    r.mtllib = mtllib_;
    Mesh& m = r.mesh;
    m.V = pos_.take();
    m.F = tri_v_.take();
    if (faces_vt_ == 1) {
      m.UV = uv_.take();
      m.FUV = tri_t_.take();
    }
    return r;
  }

  std::string_view text_;
  const fs::path& name_;
  long line_ = 0;
  RowBuffer<MatX3f> pos_;
  RowBuffer<MatX2f> uv_;
  RowBuffer<MatX3i> tri_v_, tri_t_;
  Eigen::Index faces_guess_ = 0;
  std::vector<int> corners_v_, corners_t_;
  size_t num_normals_ = 0;
  int faces_vt_ = -1;
  long first_face_line_ = 0;
  std::string mtllib_;
};

// ---------------------------------------------------------------- writing helpers

inline char* put(char* p, std::string_view s) {
  std::memcpy(p, s.data(), s.size());
  return p + s.size();
}
inline char* put_float(char* p, float x) {
  // Shortest text that reads back to the same float: exact round trip.
  if (x == 0.f) x = 0.f;  // no "-0"
  return std::to_chars(p, p + 32, x).ptr;
}
inline char* put_int(char* p, int x) { return std::to_chars(p, p + 16, x).ptr; }

void check_mesh(const Mesh& m) {
  assert(m.FUV.rows() == 0 || m.FUV.rows() == m.F.rows());
  assert(m.F.size() == 0 || (m.F.minCoeff() >= 0 && m.F.maxCoeff() < m.V.rows()));
  assert(m.FUV.size() == 0 || (m.FUV.minCoeff() >= 0 && m.FUV.maxCoeff() < m.UV.rows()));
  (void)m;
}

// ---------------------------------------------------------------- PLY

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8:
      return 1;
    case PlyType::I16:
    case PlyType::U16:
      return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
      return 4;
    case PlyType::F64:
      return 8;
  }
  return 0;
}
bool is_integer(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

bool parse_type(const std::string& s, PlyType& t) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
      {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
      {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
      {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
      {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
      {"float64", PlyType::F64}};
  for (const auto& [n, ty] : names)
    if (s == n) {
      t = ty;
      return true;
    }
  return false;
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::U8;
  PlyType type = PlyType::F32;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
  // Fewest bytes one instance can take: bounds the reservation for a lying count.
  size_t min_bytes(bool ascii) const {
    size_t n = 0;
    for (const auto& p : props)
      n += ascii ? 2 : (p.list ? type_size(p.count_type) : type_size(p.type));
    return std::max<size_t>(n, 1);
  }
};

// Reads the values of a PLY body, in ASCII or binary, with bounds checks. The
// caller names the element being read (`where`) for the messages.
class PlyBody {
 public:
  PlyBody(std::string_view bytes, size_t offset, PlyFormat format, const fs::path& name, long line)
      : p_(bytes.data() + offset),
        e_(bytes.data() + bytes.size()),
        format_(format),
        name_(name),
        line_(line) {}

  // Called before each element instance.
  void begin(const std::string& elem, uint64_t index) {
    elem_ = &elem;
    index_ = index;
    if (format_ == PlyFormat::Ascii) {
      // Instances are one per line; blank lines between them are tolerated.
      for (;;) {
        p_ = skip_space(p_, e_);
        if (p_ < e_ && *p_ == '\n') {
          ++p_;
          ++line_;
          continue;
        }
        break;
      }
    }
  }
  // Called after each instance: in ASCII, the line must end here.
  void end() {
    if (format_ != PlyFormat::Ascii) return;
    p_ = skip_space(p_, e_);
    if (p_ < e_ && *p_ != '\n')
      fail("more values than the header's properties declare (found " + snippet(p_, e_) +
           "); fix the header or the data");
  }

  double read(PlyType t) { return format_ == PlyFormat::Ascii ? read_ascii(t) : read_binary(t); }

  [[noreturn]] void fail(const std::string& problem) const {
    std::string what = *elem_ + " " + std::to_string(index_) + ": " + problem;
    throw parse_error(name_, format_ == PlyFormat::Ascii ? line_ : 0, what);
  }

  size_t remaining() const { return static_cast<size_t>(e_ - p_); }

 private:
  double read_binary(PlyType t) {
    const size_t n = type_size(t);
    if (static_cast<size_t>(e_ - p_) < n)
      fail("the file ends early (truncated?); copy or export the mesh again");
    unsigned char b[8];
    std::memcpy(b, p_, n);
    p_ += n;
    const bool big = format_ == PlyFormat::BinaryBigEndian;
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
    switch (t) {
      case PlyType::I8:
        return static_cast<double>(static_cast<int8_t>(b[0]));
      case PlyType::U8:
        return static_cast<double>(b[0]);
      case PlyType::I16: {
        int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::U16: {
        uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case PlyType::I32: {
        int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::U32: {
        uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::F32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case PlyType::F64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0;
  }

  double read_ascii(PlyType t) {
    p_ = skip_space(p_, e_);
    if (p_ == e_ || *p_ == '\n')
      fail(p_ == e_
               ? "the file ends early (truncated?); copy or export the mesh again"
               : "the line has fewer values than the header's properties declare (truncated?); "
                 "fix the line");
    const char* s = p_;
    if (*s == '+') ++s;
    double v = 0;
    const char* q;
    if (is_integer(t)) {
      long long i = 0;
      auto r = std::from_chars(s, e_, i);
      q = r.ptr;
      if (r.ec != std::errc() || (q < e_ && !is_space(*q) && *q != '\n'))
        fail("expected an integer, found " + snippet(p_, e_) + "; fix the value or the header");
      v = static_cast<double>(i);
    } else {
      auto r = std::from_chars(s, e_, v);
      q = r.ptr;
      if (r.ec == std::errc::result_out_of_range)
        fail("number " + snippet(p_, e_) + " is out of range; fix the value");
      if (r.ec != std::errc() || (q < e_ && !is_space(*q) && *q != '\n'))
        fail("expected a number, found " + snippet(p_, e_) + "; fix the value");
      if (t == PlyType::F32 && std::isfinite(v) && std::abs(v) > std::numeric_limits<float>::max())
        fail("number " + snippet(p_, e_) + " is out of range for a float; fix the value");
    }
    p_ = q;
    return v;
  }

  const char* p_;
  const char* e_;
  PlyFormat format_;
  const fs::path& name_;
  long line_;
  const std::string* elem_ = nullptr;
  uint64_t index_ = 0;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
  long body_line = 0;  // line number of the first body line (ASCII)
};

PlyHeader parse_ply_header(std::string_view bytes, const fs::path& name) {
  PlyHeader h;
  const char* const begin = bytes.data();
  const char* p = begin;
  const char* const end = begin + bytes.size();
  long line = 0;
  bool have_format = false, done = false;
  while (!done) {
    ++line;
    if (p >= end)
      throw parse_error(name, line,
                        "the header ends without end_header (truncated?); re-export the mesh");
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol)
      throw parse_error(name, line,
                        "the header ends without end_header (truncated?); re-export the mesh");
    // Tokens of this header line.
    std::vector<std::string> tok;
    for (const char* q = p; q < eol;) {
      q = skip_space(q, eol);
      const char* t = q;
      while (q < eol && !is_space(*q)) ++q;
      if (q > t) tok.emplace_back(t, q);
    }
    p = eol + 1;
    auto fail = [&](const std::string& problem) -> Error {
      return parse_error(name, line, problem);
    };
    if (line == 1) {
      if (tok.size() != 1 || tok[0] != "ply")
        throw fail("not a PLY file (the first line must be 'ply'); check the file");
      continue;
    }
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (tok.size() != 3) throw fail("format line needs a format and a version");
      if (tok[1] == "ascii")
        h.format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian")
        h.format = PlyFormat::BinaryLittleEndian;
      else if (tok[1] == "binary_big_endian")
        h.format = PlyFormat::BinaryBigEndian;
      else
        throw fail("unknown PLY format '" + tok[1] +
                   "'; use ascii, binary_little_endian or binary_big_endian");
      if (tok[2] != "1.0")
        throw fail("unsupported PLY version '" + tok[2] + "'; only 1.0 is known");
      have_format = true;
    } else if (tok[0] == "element") {
      if (tok.size() != 3) throw fail("element line needs a name and a count");
      PlyElement e;
      e.name = tok[1];
      auto r = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != tok[2].data() + tok[2].size())
        throw fail("element count '" + tok[2] + "' is not a non-negative integer");
      h.elements.push_back(std::move(e));
    } else if (tok[0] == "property") {
      if (h.elements.empty()) throw fail("property before any element; fix the header");
      PlyProperty prop;
      if (tok.size() == 5 && tok[1] == "list") {
        prop.list = true;
        if (!parse_type(tok[2], prop.count_type) || !parse_type(tok[3], prop.type))
          throw fail("unknown type in list property '" + tok[4] + "'");
        if (!is_integer(prop.count_type))
          throw fail("list property '" + tok[4] + "' has a count of type " + tok[2] +
                     "; list counts must be integers");
        prop.name = tok[4];
      } else if (tok.size() == 3 && tok[1] != "list") {
        if (!parse_type(tok[1], prop.type))
          throw fail("unknown type '" + tok[1] + "' of property '" + tok[2] + "'");
        prop.name = tok[2];
      } else {
        throw fail(
            "malformed property line; expected 'property TYPE NAME' or "
            "'property list COUNT_TYPE TYPE NAME'");
      }
      h.elements.back().props.push_back(std::move(prop));
    } else if (tok[0] == "end_header") {
      done = true;
    } else {
      throw fail("unknown header line '" + tok[0] + "'; fix the header");
    }
  }
  if (!have_format)
    throw parse_error(name, 2, "the header has no format line; add 'format ascii 1.0' or similar");
  h.body_offset = static_cast<size_t>(p - begin);
  h.body_line = line + 1;
  return h;
}

// A number read from a file, for messages (any double, no overflowing casts).
std::string show(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", x);
  return b;
}

// A double as float with no out-of-range conversion (NaN stays NaN, huge becomes inf).
float to_float(double x) {
  if (std::isfinite(x) && std::abs(x) > std::numeric_limits<float>::max())
    return x > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
  return static_cast<float>(x);
}

bool name_in(const std::string& n, std::initializer_list<const char*> names) {
  for (const char* c : names)
    if (n == c) return true;
  return false;
}

}  // namespace

ObjResult parse_obj(std::string_view text, const fs::path& name) {
  return ObjParser(text, name).run();
}

ObjResult read_obj(const fs::path& path) { return parse_obj(read_file(path), path); }

fs::path read_mtl_map_kd(const fs::path& mtl_path) {
  const std::string text = read_file(mtl_path);
  const char* p = text.data();
  const char* const end = p + text.size();
  while (p < end) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    const char* s = skip_space(p, eol);
    const char* k = s;
    while (s < eol && !is_space(*s)) ++s;
    if (lower(std::string(k, s)) == "map_kd") {
      // Skip texture options (-o 0 0 0, -s 1 1 1, -clamp on, -bm 0.5, ...): an option
      // starts with '-' and takes the numbers / on / off / channel letters after it.
      auto next_token = [&](const char*& a, const char*& b) {
        a = skip_space(s, eol);
        b = a;
        while (b < eol && !is_space(*b)) ++b;
      };
      const char *a, *b;
      next_token(a, b);
      while (a < eol && *a == '-' && b - a > 1 && !std::isdigit(static_cast<unsigned char>(a[1]))) {
        s = b;
        for (;;) {
          next_token(a, b);
          std::string tok(a, b);
          double ignored;
          bool numeric = !tok.empty() && std::from_chars(a, b, ignored).ptr == b;
          if (a < eol && (numeric || tok == "on" || tok == "off" || tok.size() == 1)) {
            s = b;
          } else {
            break;
          }
        }
        next_token(a, b);
      }
      const char* q = eol;
      while (q > a && is_space(q[-1])) --q;
      std::string file(a, q);
      std::replace(file.begin(), file.end(), '\\', '/');
      if (!file.empty()) return mtl_path.parent_path() / file;
    }
    p = eol + 1;
  }
  return {};
}

void write_obj(const fs::path& path, const Mesh& mesh, const std::string& texture_name) {
  check_mesh(mesh);
  const bool uv = mesh.has_uv();
  std::string mtl_name;
  if (!texture_name.empty()) {
    fs::path mtl = path;
    mtl.replace_extension(".mtl");
    mtl_name = mtl.filename().string();
    std::string m = "# Heightface\nnewmtl skin\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " +
                    texture_name + "\n";
    write_file_atomic(mtl, m);
  }
  // An upper bound of the text size, so the buffer never grows: a float takes at most
  // 15 characters, an int at most 11.
  const size_t bound = 256 + mtl_name.size() + static_cast<size_t>(mesh.V.rows()) * (3 * 16 + 3) +
                       static_cast<size_t>(mesh.UV.rows()) * (2 * 16 + 4) +
                       static_cast<size_t>(mesh.F.rows()) * (6 * 12 + 8);
  std::string buf(bound, '\0');
  char* p = buf.data();
  p = put(p, "# Heightface scan mesh\n");
  if (!mtl_name.empty()) {
    p = put(p, "mtllib ");
    p = put(p, mtl_name);
    p = put(p, "\nusemtl skin\n");
  }
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    p = put(p, "v ");
    p = put_float(p, mesh.V(i, 0));
    *p++ = ' ';
    p = put_float(p, mesh.V(i, 1));
    *p++ = ' ';
    p = put_float(p, mesh.V(i, 2));
    *p++ = '\n';
  }
  if (uv) {
    for (Eigen::Index i = 0; i < mesh.UV.rows(); ++i) {
      p = put(p, "vt ");
      p = put_float(p, mesh.UV(i, 0));
      *p++ = ' ';
      p = put_float(p, mesh.UV(i, 1));
      *p++ = '\n';
    }
  }
  for (Eigen::Index i = 0; i < mesh.F.rows(); ++i) {
    *p++ = 'f';
    for (int c = 0; c < 3; ++c) {
      *p++ = ' ';
      p = put_int(p, mesh.F(i, c) + 1);
      if (uv) {
        *p++ = '/';
        p = put_int(p, mesh.FUV(i, c) + 1);
      }
    }
    *p++ = '\n';
  }
  buf.resize(static_cast<size_t>(p - buf.data()));
  write_file_atomic(path, buf);
}

Mesh parse_ply(std::string_view bytes, const fs::path& name) {
  const PlyHeader h = parse_ply_header(bytes, name);
  const bool ascii = h.format == PlyFormat::Ascii;
  const PlyElement *vert_elem = nullptr, *face_elem = nullptr;
  for (const auto& e : h.elements) {
    if (e.name == "vertex" && !vert_elem) vert_elem = &e;
    if (e.name == "face" && !face_elem) face_elem = &e;
  }
  if (!vert_elem)
    throw parse_error(name, 0, "the PLY header declares no vertex element; re-export the mesh");
  if (vert_elem->count > static_cast<uint64_t>(std::numeric_limits<int>::max()))
    throw parse_error(name, 0, "too many vertices (" + std::to_string(vert_elem->count) + ")");
  const int nv = static_cast<int>(vert_elem->count);

  PlyBody body(bytes, h.body_offset, h.format, name, h.body_line);
  RowBuffer<MatX3f> V;
  RowBuffer<MatX2f> vertex_uv, corner_uv;
  RowBuffer<MatX3i> F, FUV;
  bool has_vertex_uv = false, has_face_uv = false;
  std::vector<int> corners;
  std::vector<float> tex;

  for (const PlyElement& el : h.elements) {
    const size_t can_hold = body.remaining() / el.min_bytes(ascii);
    const auto reserve = static_cast<Eigen::Index>(std::min<uint64_t>(el.count, can_hold));
    if (&el == vert_elem) {
      // Which property is which coordinate (-1: absent).
      int slot_of[5] = {-1, -1, -1, -1, -1};  // x y z u v
      std::vector<int> slot(el.props.size(), -1);
      for (size_t i = 0; i < el.props.size(); ++i) {
        const auto& pr = el.props[i];
        int s = -1;
        if (pr.name == "x")
          s = 0;
        else if (pr.name == "y")
          s = 1;
        else if (pr.name == "z")
          s = 2;
        else if (name_in(pr.name, {"u", "s", "texture_u", "texture_s"}))
          s = 3;
        else if (name_in(pr.name, {"v", "t", "texture_v", "texture_t"}))
          s = 4;
        if (s >= 0 && !pr.list && slot_of[s] < 0) {
          slot_of[s] = static_cast<int>(i);
          slot[i] = s;
        }
      }
      for (int s = 0; s < 3; ++s)
        if (slot_of[s] < 0)
          throw parse_error(name, 0,
                            std::string("the vertex element has no '") + "xyz"[s] +
                                "' property; re-export the mesh with positions");
      has_vertex_uv = slot_of[3] >= 0 && slot_of[4] >= 0;
      V.reserve(reserve);
      if (has_vertex_uv) vertex_uv.reserve(reserve);
      for (uint64_t k = 0; k < el.count; ++k) {
        body.begin(el.name, k);
        double val[5] = {0, 0, 0, 0, 0};
        for (size_t i = 0; i < el.props.size(); ++i) {
          const auto& pr = el.props[i];
          if (pr.list) {
            double n = body.read(pr.count_type);
            if (n < 0) body.fail("list '" + pr.name + "' has a negative length");
            for (double j = 0; j < n; ++j) body.read(pr.type);
          } else {
            double x = body.read(pr.type);
            if (slot[i] >= 0) val[slot[i]] = x;
          }
        }
        body.end();
        for (int s = 0; s < (has_vertex_uv ? 5 : 3); ++s)
          if (!std::isfinite(to_float(val[s])))
            body.fail(std::string("coordinate ") + "xyzuv"[s] +
                      " is not a finite number (NaN or infinity); re-export the mesh or remove the "
                      "vertex");
        float* r = V.append();
        r[0] = to_float(val[0]);
        r[1] = to_float(val[1]);
        r[2] = to_float(val[2]);
        if (has_vertex_uv) {
          float* t = vertex_uv.append();
          t[0] = to_float(val[3]);
          t[1] = to_float(val[4]);
        }
      }
    } else if (&el == face_elem) {
      int idx_prop = -1, tex_prop = -1;
      for (size_t i = 0; i < el.props.size(); ++i) {
        const auto& pr = el.props[i];
        if (pr.list && idx_prop < 0 && name_in(pr.name, {"vertex_indices", "vertex_index"}))
          idx_prop = static_cast<int>(i);
        if (pr.list && tex_prop < 0 && pr.name == "texcoord") tex_prop = static_cast<int>(i);
      }
      if (idx_prop < 0)
        throw parse_error(name, 0,
                          "the face element has no vertex_indices list; re-export the mesh");
      has_face_uv = tex_prop >= 0;
      F.reserve(reserve);
      if (has_face_uv) FUV.reserve(reserve);
      for (uint64_t k = 0; k < el.count; ++k) {
        body.begin(el.name, k);
        corners.clear();
        tex.clear();
        for (size_t i = 0; i < el.props.size(); ++i) {
          const auto& pr = el.props[i];
          if (!pr.list) {
            body.read(pr.type);
            continue;
          }
          const double n = body.read(pr.count_type);
          if (n < 0) body.fail("list '" + pr.name + "' has a negative length");
          if (static_cast<int>(i) == idx_prop) {
            if (n < 3)
              body.fail("has " + show(n) +
                        " corners, at least 3 are needed; fix or remove the face");
            for (double j = 0; j < n; ++j) {
              double x = body.read(pr.type);
              if (!(x >= 0 && x < nv) || x != std::floor(x))
                body.fail("corner " + std::to_string(corners.size() + 1) + " refers to vertex " +
                          show(x) + " but the file has " + std::to_string(nv) +
                          " vertices (indices start at 0); fix the index or re-export the mesh");
              corners.push_back(static_cast<int>(x));
            }
          } else if (static_cast<int>(i) == tex_prop) {
            for (double j = 0; j < n; ++j) {
              double x = body.read(pr.type);
              if (!std::isfinite(to_float(x)))
                body.fail("texcoord value is not a finite number; re-export the mesh");
              tex.push_back(to_float(x));
            }
          } else {
            for (double j = 0; j < n; ++j) body.read(pr.type);
          }
        }
        body.end();
        if (has_face_uv && tex.size() != 2 * corners.size())
          body.fail("texcoord has " + std::to_string(tex.size()) + " values for " +
                    std::to_string(corners.size()) +
                    " corners (2 per corner are needed); re-export the mesh");
        const int base = static_cast<int>(corner_uv.size());
        if (has_face_uv) {
          if (corner_uv.size() + static_cast<Eigen::Index>(corners.size()) >=
              std::numeric_limits<int>::max())
            body.fail("too many texture coordinates for one mesh");
          for (size_t c = 0; c < corners.size(); ++c) {
            float* t = corner_uv.append();
            t[0] = tex[2 * c];
            t[1] = tex[2 * c + 1];
          }
        }
        for (size_t c = 1; c + 1 < corners.size(); ++c) {
          int* f = F.append();
          f[0] = corners[0];
          f[1] = corners[c];
          f[2] = corners[c + 1];
          if (has_face_uv) {
            int* t = FUV.append();
            t[0] = base;
            t[1] = base + static_cast<int>(c);
            t[2] = base + static_cast<int>(c) + 1;
          }
        }
      }
    } else if (!el.props.empty()) {  // an element without properties has no data
      for (uint64_t k = 0; k < el.count; ++k) {
        body.begin(el.name, k);
        for (const auto& pr : el.props) {
          if (pr.list) {
            double n = body.read(pr.count_type);
            if (n < 0) body.fail("list '" + pr.name + "' has a negative length");
            for (double j = 0; j < n; ++j) body.read(pr.type);
          } else {
            body.read(pr.type);
          }
        }
        body.end();
      }
    }
  }

  Mesh m;
  m.V = V.take();
  m.F = F.take();
  if (has_face_uv) {
    m.UV = corner_uv.take();
    m.FUV = FUV.take();
  } else if (has_vertex_uv && m.F.rows() > 0) {
    m.UV = vertex_uv.take();
    m.FUV = m.F;
  }
  return m;
}

Mesh read_ply(const fs::path& path) { return parse_ply(read_file(path), path); }

Mesh read_mesh(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") return read_obj(path).mesh;
  if (ext == ".ply") return read_ply(path);
  throw Error(path.string() + ": unknown mesh type '" + ext + "'; use .obj or .ply");
}

namespace {

template <typename T>
char* put_binary(char* p, T value, bool big) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  std::memcpy(p, b, sizeof(T));
  return p + sizeof(T);
}

}  // namespace

std::string format_ply(const Mesh& mesh, PlyFormat format) {
  check_mesh(mesh);
  const bool uv = mesh.has_uv();
  std::string header = "ply\nformat ";
  header += format == PlyFormat::Ascii                ? "ascii"
            : format == PlyFormat::BinaryLittleEndian ? "binary_little_endian"
                                                      : "binary_big_endian";
  header += " 1.0\ncomment Heightface scan mesh\nelement vertex " + std::to_string(mesh.V.rows()) +
            "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
            std::to_string(mesh.F.rows()) + "\nproperty list uchar int vertex_indices\n";
  if (uv) header += "property list uchar float texcoord\n";
  header += "end_header\n";
  const size_t bound = header.size() + static_cast<size_t>(mesh.V.rows()) * (3 * 16 + 2) +
                       static_cast<size_t>(mesh.F.rows()) * (3 * 12 + 4 + (uv ? 6 * 16 + 3 : 0));
  std::string buf(bound, '\0');
  char* p = put(buf.data(), header);
  if (format == PlyFormat::Ascii) {
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      p = put_float(p, mesh.V(i, 0));
      *p++ = ' ';
      p = put_float(p, mesh.V(i, 1));
      *p++ = ' ';
      p = put_float(p, mesh.V(i, 2));
      *p++ = '\n';
    }
    for (Eigen::Index i = 0; i < mesh.F.rows(); ++i) {
      *p++ = '3';
      for (int c = 0; c < 3; ++c) {
        *p++ = ' ';
        p = put_int(p, mesh.F(i, c));
      }
      if (uv) {
        p = put(p, " 6");
        for (int c = 0; c < 3; ++c)
          for (int k = 0; k < 2; ++k) {
            *p++ = ' ';
            p = put_float(p, mesh.UV(mesh.FUV(i, c), k));
          }
      }
      *p++ = '\n';
    }
  } else {
    const bool big = format == PlyFormat::BinaryBigEndian;
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
      for (int k = 0; k < 3; ++k) p = put_binary(p, mesh.V(i, k), big);
    for (Eigen::Index i = 0; i < mesh.F.rows(); ++i) {
      *p++ = 3;
      for (int c = 0; c < 3; ++c) p = put_binary(p, static_cast<int32_t>(mesh.F(i, c)), big);
      if (uv) {
        *p++ = 6;
        for (int c = 0; c < 3; ++c)
          for (int k = 0; k < 2; ++k) p = put_binary(p, mesh.UV(mesh.FUV(i, c), k), big);
      }
    }
  }
  buf.resize(static_cast<size_t>(p - buf.data()));
  return buf;
}

void write_ply(const fs::path& path, const Mesh& mesh, PlyFormat format) {
  write_file_atomic(path, format_ply(mesh, format));
}

void write_ply_binary(const fs::path& path, const Mesh& mesh) {
  write_ply(path, mesh, PlyFormat::BinaryLittleEndian);
}

}  // namespace hf
