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

// Whole file into memory with one read (faster than streams for big meshes).
std::string slurp(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(path.string() + ": cannot open the file; check that it exists and is readable");
  std::string data;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    long size = std::ftell(f);
    if (size > 0) {
      std::rewind(f);
      data.resize(static_cast<size_t>(size));
      size_t got = std::fread(data.data(), 1, data.size(), f);
      data.resize(got);
    }
  }
  // Not seekable (a pipe) or grew meanwhile: read the rest in chunks.
  char chunk[65536];
  size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) data.append(chunk, n);
  bool failed = std::ferror(f);
  std::fclose(f);
  if (failed) throw Error(path.string() + ": reading the file failed; check the disk");
  return data;
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r'; }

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
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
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
        if (is_space(p[1])) ++nv;
        else if (p[1] == 't' && end - p >= 3 && is_space(p[2])) ++nt;
      } else if (end - p >= 2 && p[0] == 'f' && is_space(p[1])) {
        ++nf;
      }
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
      if (!eol) break;
      p = eol + 1;
    }
    pos_.reserve(nv);
    uv_.reserve(nt);
    tri_v_.reserve(nf);
    faces_guess_ = nf;
  }

  [[noreturn]] void fail(const std::string& problem) const { throw parse_error(name_, line_, problem); }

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
  const char* number(const char* p, const char* e, float& out, const char* what, int i, int n) const {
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
      fail("face has " + std::to_string(corner) +
           " corner" + (corner == 1 ? "" : "s") + ", at least 3 are needed (a truncated line?); fix or remove the face");
    if (faces_vt_ < 0) {
      faces_vt_ = face_vt;
      first_face_line_ = line_;
      if (face_vt) tri_t_.reserve(faces_guess_);
    } else if (faces_vt_ != face_vt) {
      fail(std::string("this face ") + (face_vt ? "has" : "has no") +
           " texture coordinates but the face on line " + std::to_string(first_face_line_) +
           (faces_vt_ ? " has them" : " has none") +
           "; give every face v/vt references (or none)");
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

}  // namespace

ObjResult parse_obj(std::string_view text, const fs::path& name) {
  return ObjParser(text, name).run();
}

ObjResult read_obj(const fs::path& path) { return parse_obj(slurp(path), path); }

fs::path read_mtl_map_kd(const fs::path& mtl_path) {
  const std::string text = slurp(mtl_path);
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

}  // namespace hf
