#pragma once
// The shaders/*.glsl files, embedded at build time by engine/embed_shaders.cmake.

#include <string>

namespace hf::engine {

// The text of shaders/<name> as it was at build time; nullptr if none.
const char* embedded_shader(const char* name);
inline const char* embedded_shader(const std::string& name) {
  return embedded_shader(name.c_str());
}

}  // namespace hf::engine
