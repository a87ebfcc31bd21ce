#include "engine/gl/shader.h"

#include <cstdlib>
#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <regex>
#include <sstream>
#include <utility>

#include "engine/gl/context.h"
#include "engine/gl/embedded_shaders.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::engine {

namespace {

// Expands `#include "x.glsl"` lines and inserts the defines after #version.
// Each file gets a source-string number (GLSL `#line L S`) so the compiler's
// log can be mapped back to file names; `files` collects them in order.
std::string preprocess(const std::string& name, const std::string& text,
                       const std::vector<std::string>& defines, std::vector<std::string>& files,
                       int depth) {
  if (depth > 8) throw Error("shaders/" + name + ": #include nested too deeply (a cycle?)");
  const int index = static_cast<int>(files.size());
  files.push_back(name);
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  int number = 0;
  static const std::regex include_re(R"re(^\s*#\s*include\s+"([^"]+)"\s*$)re");
  static const std::regex version_re(R"re(^\s*#\s*version\b.*)re");
  while (std::getline(in, line)) {
    ++number;
    std::smatch m;
    if (std::regex_match(line, m, include_re)) {
      const std::string child = m[1];
      out << "#line 1 " << files.size() << "\n"
          << preprocess(child, shader_text(child), {}, files, depth + 1) << "\n"
          << "#line " << number + 1 << " " << index << "\n";
    } else if (std::regex_match(line, version_re)) {
      out << line << "\n";
      for (const auto& d : defines) out << "#define " << d << "\n";
      out << "#line " << number + 1 << " " << index << "\n";
    } else {
      out << line << "\n";
    }
  }
  return out.str();
}

// Rewrites Mesa ("S:L(C): error: ...") and NVIDIA ("S(L) : error ...") log
// lines to "shaders/FILE:L: error: ...".
std::string map_log(const std::string& log, const std::vector<std::string>& files) {
  static const std::regex mesa_re(R"re(^(\d+):(\d+)\((\d+)\):\s*(.*)$)re");
  static const std::regex nv_re(R"re(^(\d+)\((\d+)\)\s*:\s*(.*)$)re");
  std::istringstream in(log);
  std::ostringstream out;
  std::string line;
  auto file_of = [&](const std::string& s) {
    const size_t i = std::stoul(s);
    return "shaders/" + (i < files.size() ? files[i] : "<string " + s + ">");
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::smatch m;
    if (std::regex_match(line, m, mesa_re))
      out << file_of(m[1]) << ":" << m[2] << ":" << m[3] << ": " << m[4] << "\n";
    else if (std::regex_match(line, m, nv_re))
      out << file_of(m[1]) << ":" << m[2] << ": " << m[3] << "\n";
    else
      out << line << "\n";
  }
  return out.str();
}

GLuint compile(const ShaderSource& src, const std::vector<std::string>& defines) {
  std::vector<std::string> files;
  const std::string text = preprocess(src.name, src.text, defines, files, 0);
  GLuint sh = glCreateShader(src.stage);
  const char* p = text.c_str();
  glShaderSource(sh, 1, &p, nullptr);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetShaderiv(sh, GL_INFO_LOG_LENGTH, &n);
    std::string log(static_cast<size_t>(std::max(n, 1)), '\0');
    glGetShaderInfoLog(sh, n, nullptr, log.data());
    glDeleteShader(sh);
    throw Error("cannot compile shaders/" + src.name + ":\n" + map_log(log.c_str(), files));
  }
  return sh;
}

}  // namespace

std::string shader_text(const std::string& name) {
  if (const char* dir = std::getenv("HEIGHTFACE_SHADERS_DIR"); dir && *dir) {
    const std::filesystem::path p = std::filesystem::path(dir) / name;
    if (std::filesystem::exists(p)) return read_file(p);
  }
  if (const char* s = embedded_shader(name)) return s;
  throw Error("no shader named shaders/" + name +
              " (neither in $HEIGHTFACE_SHADERS_DIR nor embedded): rebuild after adding it");
}

GLenum shader_stage_of(const std::string& name) {
  auto ends = [&](const char* suffix) {
    const std::string s(suffix);
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".vert.glsl")) return GL_VERTEX_SHADER;
  if (ends(".frag.glsl")) return GL_FRAGMENT_SHADER;
  if (ends(".geom.glsl")) return GL_GEOMETRY_SHADER;
  if (ends(".tesc.glsl")) return GL_TESS_CONTROL_SHADER;
  if (ends(".tese.glsl")) return GL_TESS_EVALUATION_SHADER;
  throw Error("shaders/" + name +
              ": cannot tell the stage (name it *.vert.glsl, *.frag.glsl, ...)");
}

Program Program::from_files(const std::vector<std::string>& names,
                            const std::vector<std::string>& defines,
                            const std::vector<std::string>& feedback) {
  std::vector<ShaderSource> sources;
  for (const auto& n : names) sources.push_back({shader_stage_of(n), n, shader_text(n)});
  return from_sources(sources, defines, feedback);
}

Program Program::from_sources(const std::vector<ShaderSource>& sources,
                              const std::vector<std::string>& defines,
                              const std::vector<std::string>& feedback) {
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  std::string names;
  try {
    for (const auto& s : sources) {
      shaders.push_back(compile(s, defines));
      names += (names.empty() ? "" : " + ") + ("shaders/" + s.name);
    }
  } catch (...) {
    cleanup();
    throw;
  }
  GLuint prog = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(prog, s);
  if (!feedback.empty()) {
    std::vector<const char*> names_c;
    for (const auto& f : feedback) names_c.push_back(f.c_str());
    glTransformFeedbackVaryings(prog, static_cast<GLsizei>(names_c.size()), names_c.data(),
                                GL_INTERLEAVED_ATTRIBS);
  }
  glLinkProgram(prog);
  cleanup();
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint n = 0;
    glGetProgramiv(prog, GL_INFO_LOG_LENGTH, &n);
    std::string log(static_cast<size_t>(std::max(n, 1)), '\0');
    glGetProgramInfoLog(prog, n, nullptr, log.data());
    glDeleteProgram(prog);
    throw Error("cannot link " + names + ":\n" + std::string(log.c_str()));
  }
  return Program(prog);
}

Program::~Program() {
  if (id_ && may_delete_gl_names()) glDeleteProgram(id_);
}

Program::Program(Program&& o) noexcept
    : id_(std::exchange(o.id_, 0)), locations_(std::move(o.locations_)) {}

Program& Program::operator=(Program&& o) noexcept {
  if (this != &o) {
    if (id_ && may_delete_gl_names()) glDeleteProgram(id_);
    id_ = std::exchange(o.id_, 0);
    locations_ = std::move(o.locations_);
  }
  return *this;
}

GLint Program::uniform(const char* name) const {
  auto it = locations_.find(name);
  if (it != locations_.end()) return it->second;
  const GLint loc = glGetUniformLocation(id_, name);
  locations_.emplace(name, loc);
  return loc;
}

void Program::set(const char* n, int v) const { glUniform1i(uniform(n), v); }
void Program::set(const char* n, float v) const { glUniform1f(uniform(n), v); }
void Program::set(const char* n, const glm::vec2& v) const {
  glUniform2fv(uniform(n), 1, glm::value_ptr(v));
}
void Program::set(const char* n, const glm::vec3& v) const {
  glUniform3fv(uniform(n), 1, glm::value_ptr(v));
}
void Program::set(const char* n, const glm::vec4& v) const {
  glUniform4fv(uniform(n), 1, glm::value_ptr(v));
}
void Program::set(const char* n, const glm::ivec2& v) const {
  glUniform2iv(uniform(n), 1, glm::value_ptr(v));
}
void Program::set(const char* n, const glm::mat3& v) const {
  glUniformMatrix3fv(uniform(n), 1, GL_FALSE, glm::value_ptr(v));
}
void Program::set(const char* n, const glm::mat4& v) const {
  glUniformMatrix4fv(uniform(n), 1, GL_FALSE, glm::value_ptr(v));
}

void Program::bind_block(const char* block, GLuint binding) const {
  const GLuint index = glGetUniformBlockIndex(id_, block);
  if (index != GL_INVALID_INDEX) glUniformBlockBinding(id_, index, binding);
}

}  // namespace hf::engine
