#pragma once
// GL contexts: a GLFW window (the GUI) and a headless EGL surfaceless context
// (tests, batch GPU paths). Both give OpenGL 3.3 core or higher; a headless
// context has no default framebuffer, so always draw into a Framebuffer.
#include <string>

struct GLFWwindow;

namespace hf::engine {

// What the current context is (glGetString and GL_MAJOR/MINOR_VERSION).
struct ContextInfo {
  std::string vendor, renderer, version, glsl_version;
  int major = 0, minor = 0;
  bool at_least(int maj, int min) const { return major > maj || (major == maj && minor >= min); }
};

// Queries the context current on this thread.
ContextInfo current_context_info();

// Whether a context (a Window's or a HeadlessContext) is current on this
// thread. The RAII owners of GL names (objects.h, Program) delete a name only
// then: one released with no context current (destroyed after its context,
// a destruction-order bug) is skipped, and the first such release is reported
// on stderr ("a GL object was released with no GL context current").
bool context_current();
// Calls context_current() and reports (once per process) when it is false.
bool may_delete_gl_names();

// Throws hf::Error naming `what` when glGetError reports an error (drains
// the whole error queue). Cheap enough for set-up code; not for per-draw use.
void check_gl(const char* what);

// A visible (or hidden) GLFW window with its GL 3.3+ core context, current
// on the constructing thread. Throws hf::Error when GLFW cannot open a
// display or the driver offers no GL 3.3 core context (run under
// `xvfb-run -a -s "-screen 0 1280x720x24"` on a machine without a display).
class Window {
 public:
  struct Options {
    int width = 1280, height = 720;
    std::string title = "Heightface";
    bool visible = true;
    bool vsync = true;
    int samples = 4;  // MSAA samples of the default framebuffer (0: none)
  };
  explicit Window(const Options& options);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  bool should_close() const;
  // Makes this window's context current (releasing a current EGL context).
  void make_current();
  void swap_buffers();
  // Framebuffer size in pixels (differs from the window size on HiDPI).
  void framebuffer_size(int& w, int& h) const;

 private:
  GLFWwindow* window_ = nullptr;
};

// A headless OpenGL 3.3+ core context on EGL's surfaceless platform (Mesa),
// needing no X server. Current on the constructing thread after
// construction. Throws hf::Error when EGL or the platform is missing.
class HeadlessContext {
 public:
  HeadlessContext();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void make_current();

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
};

}  // namespace hf::engine
