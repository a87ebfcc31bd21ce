// The 3D view's frame: the face (and the scan beside it in the split view)
// drawn into the target framebuffer before the panels draw over it, reusing
// the last image when nothing it shows changed.
#include <chrono>

#include "app/session/session.h"
#include "engine/gl/gl.h"

namespace hf::gui {

void viewport_draw(Session& app, int fb_width, int fb_height) {
  const auto t0 = std::chrono::steady_clock::now();
  glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
  glViewport(0, 0, fb_width, fb_height);
  glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (!app.renderer) return;
  app.renderer->update();
  if (app.timing.first_frame_s < 0) {
    glFinish();  // the first frame's synthesis, apart from its draw (--stats startup)
    app.timing.mark("first synthesis");
  }
  // Split view: the model on the left half, the scan frame on the right,
  // both seen by the same camera.
  const bool split = app.scan.on;
  const int half = split ? app.viewport[2] / 2 : app.viewport[2];
  const glm::mat4 view = app.camera.view();
  const float aspect = static_cast<float>(half) / static_cast<float>(app.viewport[3]);
  const glm::mat4 view_proj = app.camera.proj(aspect) * view;
  const glm::mat4 pose = app.pose_matrix();
  const int f = app.scan.shown;
  auto draw_view = [&](int x, int y) {
    glViewport(x, y, half, app.viewport[3]);
    app.renderer->draw(view_proj, pose, view, app.draw);
    if (split) {
      glViewport(x + half, y, app.viewport[2] - half, app.viewport[3]);
      if (app.scan.view && f >= 0)
        app.scan.view->draw(view_proj, app.scan_matrix(f), view, app.draw);
    }
  };
  // A single-sample target keeps the view's image: drawn again only when
  // something it shows changed (a multisampled one cannot take the copy).
  GLint samples = 0;
  glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
  glGetIntegerv(GL_SAMPLES, &samples);
  auto& cache = app.view_cache;
  if (samples > 1) {
    cache.target.reset();
    draw_view(app.viewport[0], app.viewport[1]);
  } else {
    const Session::ViewCache::Key key{view_proj,
                                      pose,
                                      view,
                                      app.draw,
                                      app.view_objects,
                                      app.renderer->draw_generation(),
                                      app.viewport[2],
                                      app.viewport[3],
                                      split,
                                      f};
    if (!cache.target || !(cache.key == key)) {
      if (!cache.target || cache.target->width() != key.width ||
          cache.target->height() != key.height)
        cache.target = std::make_unique<engine::OffscreenTarget>(key.width, key.height, 0);
      glBindFramebuffer(GL_FRAMEBUFFER, cache.target->draw_framebuffer());
      glClearColor(0.16f, 0.17f, 0.19f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      draw_view(0, 0);
      cache.key = key;
      ++cache.drawn;
    } else {
      ++cache.reused;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, cache.target->draw_framebuffer());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, app.target_framebuffer);
    glBlitFramebuffer(0, 0, key.width, key.height, app.viewport[0], app.viewport[1],
                      app.viewport[0] + key.width, app.viewport[1] + key.height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
  }
  glViewport(0, 0, fb_width, fb_height);
  glDisable(GL_DEPTH_TEST);
  // CPU-side time of the frame's GL calls (llvmpipe renders on submission).
  glFinish();
  const float ms =
      std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (app.timing.frame_ms.size() < 120)
    app.timing.frame_ms.push_back(ms);
  else
    app.timing.frame_ms[app.timing.frame_ms_next] = ms;
  app.timing.frame_ms_next = (app.timing.frame_ms_next + 1) % 120;
  if (app.timing.first_frame_s < 0) app.timing.mark("first face drawn");
  if (app.timing.first_frame_s < 0) app.timing.first_frame_s = app.timing.since_start();
}

}  // namespace hf::gui
