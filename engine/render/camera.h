#pragma once
// An orbit camera for the viewport: yaw/pitch around a target point at a
// distance, perspective projection; pan moves the target in the view plane.
#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace hf::engine {

struct OrbitCamera {
  glm::vec3 target{0.0f};
  float distance = 400.0f;  // mm
  float yaw = 0.0f;         // radians, around +y; 0 looks along -z (at the face's front)
  float pitch = 0.0f;       // radians, up positive
  float fov_y = glm::radians(30.0f);

  // Frames a bounding box (model coordinates, mm) from the front, for a
  // view `aspect` (width / height) wide: its front face fits both ways.
  void frame(const glm::vec3& lo, const glm::vec3& hi, float aspect = 1.0f) {
    target = 0.5f * (lo + hi);
    const glm::vec3 half = 0.5f * (hi - lo);
    const float ty = std::tan(fov_y * 0.5f), tx = ty * std::max(aspect, 1e-3f);
    distance = std::max(std::max(half.y / ty, half.x / tx) * 1.15f + half.z, 1.0f);
    yaw = pitch = 0.0f;
  }
  glm::vec3 eye() const {
    const glm::vec3 dir{std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                        std::cos(yaw) * std::cos(pitch)};
    return target + distance * dir;
  }
  glm::mat4 view() const { return glm::lookAt(eye(), target, glm::vec3(0, 1, 0)); }
  glm::mat4 proj(float aspect) const {
    return glm::perspective(fov_y, std::max(aspect, 1e-3f), distance * 0.05f, distance * 10.0f);
  }
  // Mouse drags in pixels of a viewport `height` pixels tall.
  void orbit(float dx, float dy) {
    yaw -= dx * 0.01f;
    pitch = std::clamp(pitch + dy * 0.01f, -1.5f, 1.5f);
  }
  void pan(float dx, float dy, float height) {
    const glm::mat4 v = view();
    const glm::vec3 right{v[0][0], v[1][0], v[2][0]}, up{v[0][1], v[1][1], v[2][1]};
    const float mm_per_px = 2.0f * distance * std::tan(fov_y * 0.5f) / std::max(height, 1.0f);
    target += (-dx * right + dy * up) * mm_per_px;
  }
  void zoom(float wheel_steps) {
    distance = std::clamp(distance * std::pow(0.9f, wheel_steps), 10.0f, 1e5f);
  }
  // Pixels per mm at the target for a viewport `height` pixels tall (auto LOD).
  float pixels_per_mm(float height) const {
    return height / (2.0f * distance * std::tan(fov_y * 0.5f));
  }
};

}  // namespace hf::engine
