// The GL layer: headless context, RAII objects, shader error messages.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "gl_fixture.h"
#include "model/core/error.h"

using namespace hf::engine;

TEST_CASE("gl context: headless EGL gives OpenGL 3.3 core or higher", "[gl]") {
  hf::test::gl();
  const ContextInfo info = current_context_info();
  INFO(info.renderer << " / " << info.version);
  CHECK(info.at_least(3, 3));
  CHECK_FALSE(info.renderer.empty());
}

TEST_CASE("gl objects: a triangle rendered into an FBO covers the expected pixels", "[gl]") {
  hf::test::gl();
  const int n = 64;
  Texture color = Texture::make_2d(n, n, GL_RGBA8);
  Framebuffer fb;
  fb.attach_color(0, color);
  fb.check_complete();
  // The lower-left half of the viewport: x + y < n in window coordinates.
  Program prog = Program::from_sources(
      {{GL_VERTEX_SHADER, "tri.vert.glsl",
        "#version 330 core\nlayout(location = 0) in vec2 p;\n"
        "void main() { gl_Position = vec4(p, 0.0, 1.0); }\n"},
       {GL_FRAGMENT_SHADER, "tri.frag.glsl",
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0, 0.5, 0.25, 1.0); }\n"}});
  const float verts[] = {-1, -1, 1, -1, -1, 1};
  Buffer vb;
  vb.allocate(GL_ARRAY_BUFFER, sizeof verts, verts);
  VertexArray vao;
  vao.attribute(0, vb, 2, 2 * sizeof(float), 0);
  fb.bind();
  glViewport(0, 0, n, n);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  prog.use();
  glDrawArrays(GL_TRIANGLES, 0, 3);
  check_gl("draw");
  cv::Mat px = read_pixels(fb.id(), 0, 0, 0, n, n, CV_8UC4);
  int inside = 0, wrong = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const cv::Vec4b c = px.at<cv::Vec4b>(y, x);
      const bool lit = c[3] == 255;
      // Pixel centres strictly below the diagonal are covered; on it the
      // top-left rule decides, so skip those.
      if (x + y == n - 1) continue;
      const bool expect = x + y < n - 1;
      if (lit != expect) ++wrong;
      if (lit) {
        ++inside;
        CHECK(c[0] == 255);
        CHECK(std::abs(c[1] - 128) <= 1);
        CHECK(std::abs(c[2] - 64) <= 1);
      }
    }
  CHECK(wrong == 0);
  CHECK(inside == n * (n - 1) / 2);
}

TEST_CASE("gl objects: float texture arrays round-trip every layer exactly", "[gl]") {
  hf::test::gl();
  const int w = 16, h = 8, layers = 3;
  Texture arr = Texture::make_array(w, h, layers, GL_R32F);
  std::vector<cv::Mat> images;
  for (int l = 0; l < layers; ++l) {
    cv::Mat m(h, w, CV_32FC1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) m.at<float>(y, x) = l * 1000.0f + y * 16.0f + x + 0.25f;
    arr.upload(m, l);
    images.push_back(m);
  }
  // Read each layer back through an FBO attachment.
  for (int l = 0; l < layers; ++l) {
    Framebuffer fb;
    fb.attach_color(0, arr, l);
    fb.check_complete();
    cv::Mat back = read_pixels(fb.id(), 0, 0, 0, w, h, CV_32FC1);
    CHECK(cv::norm(back, images[static_cast<size_t>(l)], cv::NORM_INF) == 0.0);
  }
  // A sub-view of a larger image (non-continuous rows) uploads correctly.
  cv::Mat big(h, w + 5, CV_32FC1, cv::Scalar(7.0f));
  images[1].copyTo(big(cv::Rect(2, 0, w, h)));
  Texture t = Texture::make_2d(w, h, GL_R32F);
  t.upload(big(cv::Rect(2, 0, w, h)));
  CHECK(cv::norm(read_texture(t, CV_32FC1), images[1], cv::NORM_INF) == 0.0);
}

TEST_CASE("gl objects: moved-from objects own nothing and destroy safely", "[gl]") {
  hf::test::gl();
  Buffer a;
  const GLuint id = a.id();
  REQUIRE(id != 0);
  Buffer b = std::move(a);
  CHECK(a.id() == 0);
  CHECK(b.id() == id);
  CHECK(glIsBuffer(id) == GL_FALSE);  // generated but never bound: not yet a buffer object
  b.allocate(GL_ARRAY_BUFFER, 16, nullptr);
  CHECK(glIsBuffer(id) == GL_TRUE);
  { Buffer c = std::move(b); }
  CHECK(glIsBuffer(id) == GL_FALSE);
  CHECK_THROWS_AS(Buffer().update(GL_ARRAY_BUFFER, 0, 4, &id), hf::Error);
}

TEST_CASE("shader: a compile error names the shader file and line", "[gl][shader]") {
  hf::test::gl();
  const char* broken =
      "#version 330 core\n"
      "out vec4 c;\n"
      "void main() {\n"
      "  c = vec4(undeclared_thing);\n"  // line 4
      "}\n";
  try {
    Program::from_sources(
        {{GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_text("fullscreen.vert.glsl")},
         {GL_FRAGMENT_SHADER, "broken.frag.glsl", broken}});
    FAIL("compiled a broken shader");
  } catch (const hf::Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("shaders/broken.frag.glsl:4:") != std::string::npos);
    CHECK(msg.find("undeclared_thing") != std::string::npos);
  }
}

TEST_CASE("shader: errors inside an included file name that file and its line", "[gl][shader]") {
  hf::test::gl();
  // common.glsl is included after 2 lines; the error is on line 3 of this file,
  // after the include, so the line mapping must resume correctly.
  const char* src =
      "#version 330 core\n"
      "#include \"common.glsl\"\n"
      "out vec4 c; void main() { c = vec4(pixel_to_uv(vec2(1.0), vec2(4.0)), nope, 1.0); }\n";
  try {
    Program::from_sources(
        {{GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_text("fullscreen.vert.glsl")},
         {GL_FRAGMENT_SHADER, "inc.frag.glsl", src}});
    FAIL("compiled a broken shader");
  } catch (const hf::Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("shaders/inc.frag.glsl:3:") != std::string::npos);
  }
  CHECK_THROWS_AS(shader_text("no_such_shader.frag.glsl"), hf::Error);
  CHECK_THROWS_AS(shader_stage_of("weird.glsl"), hf::Error);
}

TEST_CASE("shader: a link error names the programs' files", "[gl][shader]") {
  hf::test::gl();
  // The fragment shader calls a function no stage defines.
  const char* frag =
      "#version 330 core\nvec4 v_missing(); out vec4 c;\nvoid main() { c = v_missing(); }\n";
  try {
    Program::from_sources(
        {{GL_VERTEX_SHADER, "fullscreen.vert.glsl", shader_text("fullscreen.vert.glsl")},
         {GL_FRAGMENT_SHADER, "link.frag.glsl", frag}});
    FAIL("linked a call to an undefined function");
  } catch (const hf::Error& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("shaders/link.frag.glsl") != std::string::npos);
    CHECK(msg.find("v_missing") != std::string::npos);
  }
}

TEST_CASE("gl context: a GLFW window gives a GL 3.3 core context when there is a display",
          "[gl][window]") {
  if (!std::getenv("DISPLAY")) {
    WARN("no DISPLAY: run under xvfb-run to test the GLFW window");
    return;
  }
  {
    Window::Options o;
    o.width = 64;
    o.height = 48;
    o.visible = false;
    o.vsync = false;
    Window w(o);
    const ContextInfo info = current_context_info();
    CHECK(info.at_least(3, 3));
    int fw = 0, fh = 0;
    w.framebuffer_size(fw, fh);
    CHECK(fw == 64);
    CHECK(fh == 48);
    glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    cv::Mat px = read_pixels(0, 0, 0, 0, fw, fh, CV_8UC4);
    CHECK(px.at<cv::Vec4b>(10, 10)[1] == 255);
  }
  hf::test::gl();  // back to the headless context for the other tests
}
