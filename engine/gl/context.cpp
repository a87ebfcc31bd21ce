#include "engine/gl/context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "engine/gl/gl.h"
#include "model/core/error.h"

namespace hf::engine {

namespace {

const char* gl_error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

// GLFW is process-global; count the windows so it is terminated with the last.
std::mutex g_glfw_mutex;
int g_glfw_windows = 0;
std::string g_glfw_last_error;

void glfw_error_callback(int code, const char* description) {
  g_glfw_last_error = std::to_string(code) + ": " + (description ? description : "");
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string egl_error_text() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(eglGetError()));
  return buf;
}

}  // namespace

ContextInfo current_context_info() {
  ContextInfo info;
  info.vendor = gl_string(GL_VENDOR);
  info.renderer = gl_string(GL_RENDERER);
  info.version = gl_string(GL_VERSION);
  info.glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
  glGetIntegerv(GL_MAJOR_VERSION, &info.major);
  glGetIntegerv(GL_MINOR_VERSION, &info.minor);
  return info;
}

void check_gl(const char* what) {
  std::string errors;
  for (GLenum e; (e = glGetError()) != GL_NO_ERROR;) {
    if (!errors.empty()) errors += ", ";
    errors += gl_error_name(e);
    if (errors.size() > 200) break;
  }
  if (!errors.empty()) throw Error(std::string("OpenGL error in ") + what + ": " + errors);
}

bool context_current() {
  if (eglGetCurrentContext() != EGL_NO_CONTEXT) return true;
  std::lock_guard lock(g_glfw_mutex);
  return g_glfw_windows > 0 && glfwGetCurrentContext() != nullptr;
}

bool may_delete_gl_names() {
  if (context_current()) return true;
  static std::atomic<bool> reported{false};
  if (!reported.exchange(true))
    std::fprintf(stderr,
                 "heightface: a GL object was released with no GL context current (destroyed after "
                 "its context): skipped\n");
  return false;
}

// ---------------------------------------------------------------- Window

Window::Window(const Options& o) {
  std::lock_guard lock(g_glfw_mutex);
  glfwSetErrorCallback(glfw_error_callback);
  if (g_glfw_windows == 0 && !glfwInit())
    throw Error("cannot initialise GLFW (" + g_glfw_last_error +
                "): no display? Run under xvfb-run -a -s \"-screen 0 1280x720x24\"");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, o.samples);
  // GLVND cannot switch a thread from a current EGL context to GLX directly
  // (glXMakeCurrent fails with BadAccess), and glfwCreateWindow makes the new
  // context current: release the EGL one first.
  if (eglGetCurrentContext() != EGL_NO_CONTEXT)
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
  if (!window_) {
    if (g_glfw_windows == 0) glfwTerminate();
    throw Error("cannot open a " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " window with an OpenGL 3.3 core context (" + g_glfw_last_error +
                "): the driver must offer GL 3.3 core (Mesa llvmpipe does)");
  }
  ++g_glfw_windows;
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(o.vsync ? 1 : 0);
}

Window::~Window() {
  std::lock_guard lock(g_glfw_mutex);
  glfwDestroyWindow(window_);
  if (--g_glfw_windows == 0) glfwTerminate();
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::make_current() {
  if (eglGetCurrentContext() != EGL_NO_CONTEXT)
    eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  glfwMakeContextCurrent(window_);
}
void Window::swap_buffers() { glfwSwapBuffers(window_); }
void Window::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(window_, &w, &h); }

// ---------------------------------------------------------------- HeadlessContext

HeadlessContext::HeadlessContext() {
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client_ext, "EGL_MESA_platform_surfaceless"))
    throw Error(
        "headless OpenGL needs EGL's surfaceless platform (EGL_MESA_platform_surfaceless), "
        "which this EGL does not offer: install Mesa (libegl1-mesa-dev libgl1-mesa-dri)");
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_platform_display) throw Error("EGL has no eglGetPlatformDisplayEXT");
  EGLDisplay dpy =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor))
    throw Error("cannot initialise the EGL surfaceless display (EGL error " + egl_error_text() +
                ")");
  display_ = dpy;
  if (!eglBindAPI(EGL_OPENGL_API)) {
    eglTerminate(dpy);
    throw Error("EGL cannot bind the desktop OpenGL API (error " + egl_error_text() + ")");
  }
  const char* dpy_ext = eglQueryString(dpy, EGL_EXTENSIONS);
  EGLConfig config = nullptr;
  if (!has_extension(dpy_ext, "EGL_KHR_no_config_context")) {
    const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(dpy, attribs, &config, 1, &n) || n < 1) {
      eglTerminate(dpy);
      throw Error("EGL offers no OpenGL config on the surfaceless display");
    }
  }
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                3,
                                EGL_CONTEXT_MINOR_VERSION,
                                3,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) {
    eglTerminate(dpy);
    throw Error("EGL cannot create an OpenGL 3.3 core context (error " + egl_error_text() + ")");
  }
  context_ = ctx;
  make_current();
}

HeadlessContext::~HeadlessContext() {
  auto dpy = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, static_cast<EGLContext>(context_));
  // eglTerminate is reference-counted per display in Mesa only with
  // EGL_KHR_display_reference; other live contexts on the same display would
  // die with it, so leave the display initialised (it is freed at exit).
}

void HeadlessContext::make_current() {
  {
    std::lock_guard lock(g_glfw_mutex);
    if (g_glfw_windows > 0 && glfwGetCurrentContext()) glfwMakeContextCurrent(nullptr);
  }
  if (!eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                      static_cast<EGLContext>(context_)))
    throw Error("cannot make the headless EGL context current (error " + egl_error_text() + ")");
}

}  // namespace hf::engine
