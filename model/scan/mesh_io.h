#pragma once
// Mesh readers and writers: Wavefront OBJ and PLY (ASCII and binary).
// Readers are hand-written for speed (a 50k-vertex OBJ parses in a few ms) and
// strictness: every malformed input throws hf::Error "FILE:LINE: problem".
#include <filesystem>
#include <string>
#include <string_view>

#include "model/core/mesh.h"

namespace hf {

struct ObjResult {
  Mesh mesh;
  std::string mtllib;  // the mtllib named in the file, "" if none
};

// Parses OBJ text: v, vt, f with v, v/vt, v//vn, v/vt/vn; polygons fan-
// triangulated; negative indices; mtllib recorded. `name` is used in errors.
ObjResult parse_obj(std::string_view text, const std::filesystem::path& name);
ObjResult read_obj(const std::filesystem::path& path);

// The texture an .mtl file names with map_Kd (resolved against the .mtl's
// folder), empty when it names none.
std::filesystem::path read_mtl_map_kd(const std::filesystem::path& mtl_path);

// Parses PLY (ascii, binary_little_endian, binary_big_endian) with vertex x y z,
// optional per-vertex u v / s t / texture_u texture_v, faces as vertex_indices
// (or vertex_index) lists, optional per-face texcoord lists.
Mesh parse_ply(std::string_view bytes, const std::filesystem::path& name);
Mesh read_ply(const std::filesystem::path& path);

// Reads .obj or .ply by extension.
Mesh read_mesh(const std::filesystem::path& path);

// Writers (atomic). OBJ writes v, vt, f v/vt; mtllib/map_Kd when texture_name
// is not empty (the .mtl is written beside the .obj).
void write_obj(const std::filesystem::path& path, const Mesh& mesh,
               const std::string& texture_name = "");
void write_ply_binary(const std::filesystem::path& path, const Mesh& mesh);

// PLY in any of its three encodings: vertex x y z (float), face vertex_indices
// (uchar count, int indices) and, when the mesh has uv, a per-face `texcoord`
// list (6 floats: u v of each corner, MeshLab's convention). ASCII floats are
// written with the shortest text that reads back exactly.
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };
std::string format_ply(const Mesh& mesh, PlyFormat format);
void write_ply(const std::filesystem::path& path, const Mesh& mesh, PlyFormat format);

}  // namespace hf
