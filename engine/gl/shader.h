#pragma once
// Shader programs. Sources live in shaders/*.glsl, embedded into the binary
// at build time (engine/embed_shaders.cmake) so the programs are
// relocatable; setting HEIGHTFACE_SHADERS_DIR at run time loads them from
// that folder instead (edit a shader without rebuilding). A source may
// `#include "other.glsl"` (one level of shaders/); compile and link errors
// name the file and line: "shaders/face.vert.glsl:42: error: ...".
#include <glm/glm.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/gl/gl.h"

namespace hf::engine {

// One stage's source. `name` is the file name inside shaders/ (it names the
// file in error messages); `text` the GLSL, starting with #version.
struct ShaderSource {
  GLenum stage = GL_VERTEX_SHADER;
  std::string name;
  std::string text;
};

// The text of shaders/<name>: from $HEIGHTFACE_SHADERS_DIR when set, else
// the copy embedded at build time. Throws hf::Error when there is none.
std::string shader_text(const std::string& name);

// The stage of a file by its name: *.vert.glsl, *.frag.glsl, *.geom.glsl,
// *.tesc.glsl, *.tese.glsl. Throws hf::Error for anything else.
GLenum shader_stage_of(const std::string& name);

// A linked program. Move-only; glDeleteProgram in the destructor.
class Program {
 public:
  // Compiles and links the named files of shaders/. `defines` are inserted
  // after #version as "#define NAME" lines (e.g. "WIREFRAME 1").
  // `feedback` names vertex outputs captured by transform feedback
  // (interleaved, in order).
  static Program from_files(const std::vector<std::string>& names,
                            const std::vector<std::string>& defines = {},
                            const std::vector<std::string>& feedback = {});
  // Compiles and links sources given in memory (includes still resolve
  // against shaders/). Throws hf::Error with the compiler's log rewritten to
  // "shaders/NAME:LINE: ..." lines.
  static Program from_sources(const std::vector<ShaderSource>& sources,
                              const std::vector<std::string>& defines = {},
                              const std::vector<std::string>& feedback = {});

  Program() = default;
  ~Program();
  Program(Program&& o) noexcept;
  Program& operator=(Program&& o) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  GLuint id() const { return id_; }
  void use() const { glUseProgram(id_); }
  // -1 when the uniform does not exist or was optimised away (setting it is
  // then a no-op, as in GL).
  GLint uniform(const char* name) const;
  // Setters act on this program (it must be in use).
  void set(const char* name, int v) const;
  void set(const char* name, float v) const;
  void set(const char* name, const glm::vec2& v) const;
  void set(const char* name, const glm::vec3& v) const;
  void set(const char* name, const glm::vec4& v) const;
  void set(const char* name, const glm::ivec2& v) const;
  void set(const char* name, const glm::mat3& v) const;
  void set(const char* name, const glm::mat4& v) const;
  // Binds uniform block `block` to binding point `binding`; no-op if absent.
  void bind_block(const char* block, GLuint binding) const;

 private:
  explicit Program(GLuint id) : id_(id) {}
  GLuint id_ = 0;
  mutable std::unordered_map<std::string, GLint> locations_;
};

}  // namespace hf::engine
