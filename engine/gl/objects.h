#pragma once
// RAII owners of GL objects. Each is move-only, owns exactly one GL name, and
// deletes it in its destructor; a moved-from object owns nothing (id() == 0).
// They must be destroyed while their context is current.
#include <cstddef>
#include <opencv2/core.hpp>
#include <utility>

#include "engine/gl/gl.h"

namespace hf::engine {

// Move-only holder of one GL name, deleted by `Delete`.
template <void (*Delete)(GLuint)>
class GlName {
 public:
  GlName() = default;
  explicit GlName(GLuint id) : id_(id) {}
  ~GlName() { reset(); }
  GlName(GlName&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  GlName& operator=(GlName&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  GlName(const GlName&) = delete;
  GlName& operator=(const GlName&) = delete;
  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

namespace detail {
void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_renderbuffer(GLuint id);
}  // namespace detail

// A buffer object (vertex, index, uniform data).
class Buffer {
 public:
  Buffer();  // generates the name
  GLuint id() const { return name_.id(); }
  size_t size() const { return size_; }
  // (Re)allocates `bytes` and copies `data` (may be null) with glBufferData.
  void allocate(GLenum target, size_t bytes, const void* data, GLenum usage = GL_STATIC_DRAW);
  // Overwrites [offset, offset + bytes) with glBufferSubData; must fit.
  void update(GLenum target, size_t offset, size_t bytes, const void* data);

 private:
  GlName<detail::delete_buffer> name_;
  size_t size_ = 0;
};

// A vertex array object: the attribute layout of one draw.
class VertexArray {
 public:
  VertexArray();
  GLuint id() const { return name_.id(); }
  void bind() const { glBindVertexArray(name_.id()); }
  // Float attribute `index` with `components` floats from `buffer` (bound to
  // GL_ARRAY_BUFFER), `stride` and `offset` in bytes. Leaves this VAO bound.
  void attribute(GLuint index, const Buffer& buffer, int components, size_t stride, size_t offset,
                 GLenum type = GL_FLOAT);
  // Integer attribute (glVertexAttribIPointer): read as int/ivec in GLSL.
  void attribute_int(GLuint index, const Buffer& buffer, int components, size_t stride,
                     size_t offset, GLenum type = GL_INT);
  // Binds `buffer` as this VAO's element buffer.
  void elements(const Buffer& buffer);

 private:
  GlName<detail::delete_vertex_array> name_;
};

// A texture: 2D (GL_TEXTURE_2D) or layered (GL_TEXTURE_2D_ARRAY), immutable
// storage (glTexStorage), one mip level unless asked. Row 0 of every upload
// is texel row v = 0 (GL's first row): images upload top row first, so
// texture coordinate v grows downwards like image rows.
class Texture {
 public:
  // `internal_format` e.g. GL_RGBA8, GL_R32F, GL_RGBA32F, GL_DEPTH_COMPONENT32F.
  static Texture make_2d(int width, int height, GLenum internal_format, int levels = 1);
  static Texture make_array(int width, int height, int layers, GLenum internal_format,
                            int levels = 1);

  GLuint id() const { return name_.id(); }
  GLenum target() const { return target_; }
  GLenum internal_format() const { return internal_format_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int layers() const { return layers_; }
  void bind(int unit) const;

  // Uploads `image` (continuous or not; CV_8U or CV_32F, 1 to 4 channels;
  // width x height must match) into level 0, layer `layer` for arrays. A
  // 3-channel image is taken as-is (no BGR->RGB swap): the shaders see the
  // channels in memory order.
  void upload(const cv::Mat& image, int layer = 0);
  // Generates mip levels from level 0.
  void generate_mipmaps();
  // GL_LINEAR / GL_NEAREST etc. and clamp-to-edge.
  void set_filter(GLenum min_filter, GLenum mag_filter);
  void set_wrap(GLenum wrap);

 private:
  Texture(GLenum target, int w, int h, int layers, GLenum internal_format);
  GlName<detail::delete_texture> name_;
  GLenum target_ = GL_TEXTURE_2D;
  GLenum internal_format_ = GL_RGBA8;
  int width_ = 0, height_ = 0, layers_ = 1;
};

// A renderbuffer (depth or multisampled colour that is never sampled).
class Renderbuffer {
 public:
  Renderbuffer(int width, int height, GLenum internal_format, int samples = 0);
  GLuint id() const { return name_.id(); }

 private:
  GlName<detail::delete_renderbuffer> name_;
};

// A framebuffer object. Attach, then check_complete() (throws hf::Error).
class Framebuffer {
 public:
  Framebuffer();
  // A framebuffer that draws into `color` (attachment 0), checked complete;
  // the default framebuffer is bound again after.
  explicit Framebuffer(const Texture& color);
  GLuint id() const { return name_.id(); }
  void bind() const { glBindFramebuffer(GL_FRAMEBUFFER, name_.id()); }
  void attach_color(int index, const Texture& texture, int layer = -1);
  void attach_depth(const Texture& texture);
  void attach_depth(const Renderbuffer& rb);
  // Enables draw buffers 0..count-1 and throws hf::Error when incomplete.
  void check_complete(int color_count = 1);

 private:
  GlName<detail::delete_framebuffer> name_;
};

// Reads colour attachment `index` of `framebuffer` (0: the window's back
// buffer) into a cv::Mat of `cv_type` (CV_32FC1..4 or CV_8UC1..4). Row i of
// the result is GL's window-space row y + i, i.e. NOT flipped: passes that
// render images map image row r to GL row r, so the result reads as the
// image; a screenshot of the window must be flipped by the caller.
cv::Mat read_pixels(GLuint framebuffer, int index, int x, int y, int width, int height,
                    int cv_type);

// Reads level 0 of a 2D texture into a cv::Mat of `cv_type`.
cv::Mat read_texture(const Texture& texture, int cv_type);

}  // namespace hf::engine
