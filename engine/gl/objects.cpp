#include "engine/gl/objects.h"

#include <string>

#include "engine/gl/context.h"
#include "model/core/error.h"

namespace hf::engine {

namespace detail {
void delete_buffer(GLuint id) {
  if (may_delete_gl_names()) glDeleteBuffers(1, &id);
}
void delete_vertex_array(GLuint id) {
  if (may_delete_gl_names()) glDeleteVertexArrays(1, &id);
}
void delete_texture(GLuint id) {
  if (may_delete_gl_names()) glDeleteTextures(1, &id);
}
void delete_framebuffer(GLuint id) {
  if (may_delete_gl_names()) glDeleteFramebuffers(1, &id);
}
void delete_renderbuffer(GLuint id) {
  if (may_delete_gl_names()) glDeleteRenderbuffers(1, &id);
}
}  // namespace detail

namespace {

GLuint gen(void (*fn)(GLsizei, GLuint*)) {
  GLuint id = 0;
  fn(1, &id);
  return id;
}

// The GL format/type pair of a cv::Mat type.
void gl_format_of(int cv_type, GLenum& format, GLenum& type, int& bytes_per_pixel) {
  const int depth = CV_MAT_DEPTH(cv_type), cn = CV_MAT_CN(cv_type);
  static const GLenum formats[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
  if (cn < 1 || cn > 4) throw Error("GL transfer: images must have 1 to 4 channels");
  format = formats[cn - 1];
  switch (depth) {
    case CV_8U:
      type = GL_UNSIGNED_BYTE;
      bytes_per_pixel = cn;
      break;
    case CV_16U:
      type = GL_UNSIGNED_SHORT;
      bytes_per_pixel = 2 * cn;
      break;
    case CV_32F:
      type = GL_FLOAT;
      bytes_per_pixel = 4 * cn;
      break;
    case CV_32S:
      type = GL_INT;
      bytes_per_pixel = 4 * cn;
      format = (cn == 1)   ? GL_RED_INTEGER
               : (cn == 2) ? GL_RG_INTEGER
               : (cn == 3) ? GL_RGB_INTEGER
                           : GL_RGBA_INTEGER;
      break;
    default:
      throw Error("GL transfer: images must be 8-bit, 16-bit, 32-bit int or float");
  }
}

}  // namespace

// ---------------------------------------------------------------- Buffer

Buffer::Buffer() : name_(gen(glGenBuffers)) {}

void Buffer::allocate(GLenum target, size_t bytes, const void* data, GLenum usage) {
  glBindBuffer(target, id());
  glBufferData(target, static_cast<GLsizeiptr>(bytes), data, usage);
  size_ = bytes;
}

void Buffer::update(GLenum target, size_t offset, size_t bytes, const void* data) {
  if (offset + bytes > size_)
    throw Error("Buffer::update: " + std::to_string(offset + bytes) + " bytes past a buffer of " +
                std::to_string(size_));
  glBindBuffer(target, id());
  glBufferSubData(target, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes), data);
}

// ---------------------------------------------------------------- VertexArray

VertexArray::VertexArray() : name_(gen(glGenVertexArrays)) {}

void VertexArray::attribute(GLuint index, const Buffer& buffer, int components, size_t stride,
                            size_t offset, GLenum type) {
  bind();
  glBindBuffer(GL_ARRAY_BUFFER, buffer.id());
  glEnableVertexAttribArray(index);
  glVertexAttribPointer(index, components, type, GL_FALSE, static_cast<GLsizei>(stride),
                        reinterpret_cast<const void*>(offset));
}

void VertexArray::attribute_int(GLuint index, const Buffer& buffer, int components, size_t stride,
                                size_t offset, GLenum type) {
  bind();
  glBindBuffer(GL_ARRAY_BUFFER, buffer.id());
  glEnableVertexAttribArray(index);
  glVertexAttribIPointer(index, components, type, static_cast<GLsizei>(stride),
                         reinterpret_cast<const void*>(offset));
}

void VertexArray::elements(const Buffer& buffer) {
  bind();
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffer.id());
}

// ---------------------------------------------------------------- Texture

Texture::Texture(GLenum target, int w, int h, int layers, GLenum internal_format)
    : name_(gen(glGenTextures)),
      target_(target),
      internal_format_(internal_format),
      width_(w),
      height_(h),
      layers_(layers) {}

Texture Texture::make_2d(int width, int height, GLenum internal_format, int levels) {
  if (width < 1 || height < 1) throw Error("Texture::make_2d: empty size");
  Texture t(GL_TEXTURE_2D, width, height, 1, internal_format);
  glBindTexture(GL_TEXTURE_2D, t.id());
  glTexStorage2D(GL_TEXTURE_2D, levels, internal_format, width, height);
  t.set_filter(levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR, GL_LINEAR);
  t.set_wrap(GL_CLAMP_TO_EDGE);
  check_gl("Texture::make_2d");
  return t;
}

Texture Texture::make_array(int width, int height, int layers, GLenum internal_format, int levels) {
  if (width < 1 || height < 1 || layers < 1) throw Error("Texture::make_array: empty size");
  Texture t(GL_TEXTURE_2D_ARRAY, width, height, layers, internal_format);
  glBindTexture(GL_TEXTURE_2D_ARRAY, t.id());
  glTexStorage3D(GL_TEXTURE_2D_ARRAY, levels, internal_format, width, height, layers);
  t.set_filter(levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR, GL_LINEAR);
  t.set_wrap(GL_CLAMP_TO_EDGE);
  check_gl("Texture::make_array");
  return t;
}

void Texture::bind(int unit) const {
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(target_, id());
}

void Texture::upload(const cv::Mat& image, int layer) {
  if (image.cols != width_ || image.rows != height_)
    throw Error("Texture::upload: image is " + std::to_string(image.cols) + "x" +
                std::to_string(image.rows) + ", texture " + std::to_string(width_) + "x" +
                std::to_string(height_));
  if (layer < 0 || layer >= layers_) throw Error("Texture::upload: layer out of range");
  GLenum format, type;
  int bpp;
  gl_format_of(image.type(), format, type, bpp);
  glBindTexture(target_, id());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(image.step[0] / bpp));
  if (target_ == GL_TEXTURE_2D_ARRAY)
    glTexSubImage3D(target_, 0, 0, 0, layer, width_, height_, 1, format, type, image.data);
  else
    glTexSubImage2D(target_, 0, 0, 0, width_, height_, format, type, image.data);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  check_gl("Texture::upload");
}

void Texture::generate_mipmaps() {
  glBindTexture(target_, id());
  glGenerateMipmap(target_);
}

void Texture::set_filter(GLenum min_filter, GLenum mag_filter) {
  glBindTexture(target_, id());
  glTexParameteri(target_, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(min_filter));
  glTexParameteri(target_, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(mag_filter));
}

void Texture::set_wrap(GLenum wrap) {
  glBindTexture(target_, id());
  glTexParameteri(target_, GL_TEXTURE_WRAP_S, static_cast<GLint>(wrap));
  glTexParameteri(target_, GL_TEXTURE_WRAP_T, static_cast<GLint>(wrap));
}

// ---------------------------------------------------------------- Renderbuffer

Renderbuffer::Renderbuffer(int width, int height, GLenum internal_format, int samples)
    : name_(gen(glGenRenderbuffers)) {
  glBindRenderbuffer(GL_RENDERBUFFER, id());
  if (samples > 0)
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, internal_format, width, height);
  else
    glRenderbufferStorage(GL_RENDERBUFFER, internal_format, width, height);
  check_gl("Renderbuffer");
}

// ---------------------------------------------------------------- Framebuffer

Framebuffer::Framebuffer() : name_(gen(glGenFramebuffers)) {}

Framebuffer::Framebuffer(const Texture& color) : Framebuffer() {
  attach_color(0, color);
  check_complete();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Framebuffer::attach_color(int index, const Texture& texture, int layer) {
  bind();
  if (layer >= 0)
    glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + index, texture.id(), 0, layer);
  else
    glFramebufferTexture(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + index, texture.id(), 0);
}

void Framebuffer::attach_depth(const Texture& texture) {
  bind();
  glFramebufferTexture(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, texture.id(), 0);
}

void Framebuffer::attach_depth(const Renderbuffer& rb) {
  bind();
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb.id());
}

void Framebuffer::check_complete(int color_count) {
  bind();
  GLenum bufs[8];
  for (int i = 0; i < color_count && i < 8; ++i) bufs[i] = GL_COLOR_ATTACHMENT0 + i;
  if (color_count > 0)
    glDrawBuffers(color_count, bufs);
  else
    glDrawBuffer(GL_NONE);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%04X", status);
    throw Error(std::string("framebuffer incomplete (status ") + buf +
                "): check the attachments' formats and sizes");
  }
}

// ---------------------------------------------------------------- read-back

cv::Mat read_pixels(GLuint framebuffer, int index, int x, int y, int width, int height,
                    int cv_type) {
  GLenum format, type;
  int bpp;
  gl_format_of(cv_type, format, type, bpp);
  cv::Mat out(height, width, cv_type);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
  glReadBuffer(framebuffer ? GL_COLOR_ATTACHMENT0 + index : GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(x, y, width, height, format, type, out.data);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  check_gl("read_pixels");
  return out;
}

cv::Mat read_texture(const Texture& texture, int cv_type) {
  if (texture.target() != GL_TEXTURE_2D) throw Error("read_texture: only 2D textures");
  GLenum format, type;
  int bpp;
  gl_format_of(cv_type, format, type, bpp);
  cv::Mat out(texture.height(), texture.width(), cv_type);
  glBindTexture(GL_TEXTURE_2D, texture.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTexImage(GL_TEXTURE_2D, 0, format, type, out.data);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  check_gl("read_texture");
  return out;
}

}  // namespace hf::engine
