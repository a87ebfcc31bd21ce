// The GPU synthesis and displacement agree with the CPU formulas.
#include "engine/render/face_renderer.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/imgproc.hpp>

#include "gl_fixture.h"
#include "model/core/error.h"
#include "model/geom/surface.h"
#include "test_face.h"

using namespace hf::engine;

namespace {

struct CpuSynth {
  std::vector<glm::vec3> shape, normals;
  cv::Mat height, texture;
};

CpuSynth cpu_synth(const FaceData& d, const std::vector<float>& w) {
  CpuSynth s;
  s.shape = d.mean_shape;
  s.height = d.mean_height.clone();
  s.texture = d.mean_texture.clone();
  for (int k = 0; k < d.num_modes(); ++k) {
    for (int i = 0; i < d.num_landmarks(); ++i) s.shape[i] += w[k] * d.shape_modes[k][i];
    s.height += w[k] * d.height_modes[k];
    s.texture += w[k] * d.texture_modes[k];
  }
  // The ray directions of the CPU path (geom::ray_normals, the face's ray smoothing).
  hf::MatX3f V(static_cast<Eigen::Index>(s.shape.size()), 3);
  for (size_t i = 0; i < s.shape.size(); ++i)
    V.row(static_cast<Eigen::Index>(i)) << s.shape[i].x, s.shape[i].y, s.shape[i].z;
  const hf::MatX3f N = hf::geom::ray_normals(hf::test::topology_of(d), V);
  s.normals.resize(s.shape.size());
  for (size_t i = 0; i < s.shape.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    s.normals[i] = {N(r, 0), N(r, 1), N(r, 2)};
  }
  return s;
}

float bilinear(const cv::Mat& im, float x, float y) {
  const float fx = std::clamp(x - 0.5f, 0.f, float(im.cols - 1)),
              fy = std::clamp(y - 0.5f, 0.f, float(im.rows - 1));
  const int x0 = std::min(int(fx), im.cols - 1), y0 = std::min(int(fy), im.rows - 1);
  const int x1 = std::min(x0 + 1, im.cols - 1), y1 = std::min(y0 + 1, im.rows - 1);
  const float ax = fx - x0, ay = fy - y0;
  return (1 - ay) * ((1 - ax) * im.at<float>(y0, x0) + ax * im.at<float>(y0, x1)) +
         ay * ((1 - ax) * im.at<float>(y1, x0) + ax * im.at<float>(y1, x1));
}

}  // namespace

TEST_CASE("face renderer: GPU synthesis of shape, normals, height and texture matches the CPU sums",
          "[render]") {
  hf::test::gl();
  const FaceData d = hf::test::make_test_face(32, 4, 3);
  FaceRenderer r(d);
  for (const std::vector<float>& w :
       {std::vector<float>{0, 0, 0}, {1.5f, -2.0f, 0.7f}, {-3.0f, 0.2f, 2.5f}}) {
    r.set_params(w);
    const CpuSynth c = cpu_synth(d, w);
    const auto shape = r.read_coarse_shape();
    const auto normals = r.read_coarse_normals();
    float max_p = 0, max_n = 0;
    for (int i = 0; i < d.num_landmarks(); ++i) {
      max_p = std::max(max_p, glm::length(shape[i] - c.shape[i]));
      max_n = std::max(max_n, glm::length(normals[i] - c.normals[i]));
    }
    CHECK(max_p < 1e-4f);
    CHECK(max_n < 1e-5f);
    CHECK(cv::norm(r.read_height(), c.height, cv::NORM_INF) < 1e-5);
    CHECK(cv::norm(r.read_texture(), c.texture, cv::NORM_INF) < 1e-5);
  }
}

TEST_CASE("face renderer: a slider drag (one mode a frame) still gives the CPU sums", "[render]") {
  hf::test::gl();
  const FaceData d = hf::test::make_test_face(32, 4, 4);
  FaceRenderer r(d);
  std::vector<float> w{0.5f, -1.0f, 0.3f, 2.0f};
  // Drag mode 1 over many frames (the one-mode pass on the base without
  // it), then mode 3, then two at once (a full pass), then mode 1 again.
  std::vector<std::vector<float>> steps;
  for (int i = 0; i < 12; ++i) steps.push_back(w), steps.back()[1] = -2.5f + 0.45f * i;
  w = steps.back();
  for (int i = 0; i < 5; ++i) steps.push_back(w), steps.back()[3] = 2.0f - 0.9f * i;
  w = steps.back();
  w[0] = -1.0f, w[2] = 1.5f;
  steps.push_back(w);
  for (int i = 0; i < 4; ++i) steps.push_back(w), steps.back()[1] = 1.0f - 0.6f * i;
  int generation = r.synthesis_generation();
  std::vector<float> last;
  for (const auto& p : steps) {
    if (p != last) ++generation;  // a synthesis for each change, none without
    last = p;
    r.set_params(p);
    const CpuSynth c = cpu_synth(d, p);
    INFO("params " << p[0] << " " << p[1] << " " << p[2] << " " << p[3]);
    CHECK(cv::norm(r.read_height(), c.height, cv::NORM_INF) < 2e-5);
    CHECK(cv::norm(r.read_texture(), c.texture, cv::NORM_INF) < 2e-5);
    const auto shape = r.read_coarse_shape();
    float max_p = 0;
    for (int i = 0; i < d.num_landmarks(); ++i)
      max_p = std::max(max_p, glm::length(shape[i] - c.shape[i]));
    CHECK(max_p < 1e-4f);
    CHECK(r.synthesis_generation() == generation);
  }
}

TEST_CASE("face renderer: modes at 0 are left out of the sum, which stays the CPU's", "[render]") {
  hf::test::gl();
  const FaceData d = hf::test::make_test_face(32, 4, 5);
  FaceRenderer r(d);
  // Zeros between non-zero modes (the layers of those left must be the
  // right ones), a drag of a mode from 0 (its first frame sums the base
  // without it), a drag back to 0, then every mode but one at 0.
  std::vector<std::vector<float>> steps{{0, 1.5f, 0, -2.0f, 0}};
  for (float v : {0.4f, 0.8f, 1.2f}) steps.push_back(steps.back()), steps.back()[2] = v;
  for (float v : {0.6f, 0.0f}) steps.push_back(steps.back()), steps.back()[1] = v;
  steps.push_back({0, 0, 0, 0, 2.5f});
  for (const auto& p : steps) {
    r.set_params(p);
    const CpuSynth c = cpu_synth(d, p);
    INFO("params " << p[0] << " " << p[1] << " " << p[2] << " " << p[3] << " " << p[4]);
    CHECK(cv::norm(r.read_height(), c.height, cv::NORM_INF) < 2e-5);
    CHECK(cv::norm(r.read_texture(), c.texture, cv::NORM_INF) < 2e-5);
  }
}

TEST_CASE("face renderer: the synthesis runs on the support only, with the same result",
          "[render]") {
  hf::test::gl();
  FaceData d = hf::test::make_test_face(32, 4, 3);
  // Images zero outside a disc, as a model's are outside its texels.
  cv::Mat support = cv::Mat::zeros(32, 32, CV_8UC1);
  cv::circle(support, cv::Point(15, 17), 11, cv::Scalar(255), cv::FILLED);
  const cv::Mat outside = support == 0;
  d.mean_height.setTo(0, outside);
  d.mean_texture.setTo(cv::Scalar::all(0), outside);
  for (int k = 0; k < 3; ++k) {
    d.height_modes[k].setTo(0, outside);
    d.texture_modes[k].setTo(cv::Scalar::all(0), outside);
  }
  FaceRenderer all(d);
  // The same with the support given, and junk outside it (which the
  // synthesis must then never read: the result stays 0 there).
  FaceData j = d;
  j.support = support;
  j.mean_height = d.mean_height.clone();
  j.mean_height.setTo(7.0, outside);
  FaceRenderer some(j);
  for (const std::vector<float>& w :
       {std::vector<float>{1.5f, -2.0f, 0.7f}, {1.5f, 1.0f, 0.7f}, {1.5f, 0.2f, 0.7f}}) {
    all.set_params(w);
    some.set_params(w);
    const CpuSynth c = cpu_synth(d, w);
    CHECK(cv::norm(some.read_height(), c.height, cv::NORM_INF) < 1e-5);
    CHECK(cv::norm(some.read_texture(), c.texture, cv::NORM_INF) < 1e-5);
    CHECK(cv::norm(some.read_height(), all.read_height(), cv::NORM_INF) < 1e-6);
  }
}

TEST_CASE("face renderer: mode layers streamed in after the mean sum what is in", "[render]") {
  hf::test::gl();
  const FaceData full = hf::test::make_test_face(32, 4, 3);
  FaceData mean = full;
  mean.height_modes.clear();
  mean.texture_modes.clear();
  FaceRenderer r(mean);
  CHECK(r.num_modes() == 3);
  CHECK(r.modes_ready() == 0);
  const std::vector<float> w{1.5f, -2.0f, 0.7f};
  r.set_params(w);
  // Nothing but the mean is in: the mean face.
  CHECK(cv::norm(r.read_height(), full.mean_height, cv::NORM_INF) < 1e-6);
  auto layer = [&](int k) {
    cv::Mat rgba;
    const cv::Mat src[] = {full.texture_modes[k], full.height_modes[k]};
    const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
    rgba.create(32, 32, CV_32FC4);
    cv::mixChannels(src, 2, &rgba, 1, from_to, 4);
    return rgba;
  };
  // Out of order: mode 1 alone leaves the prefix empty, then 0 makes it 2.
  r.upload_mode(1, layer(1));
  CHECK(r.modes_ready() == 0);
  r.upload_mode(0, layer(0));
  CHECK(r.modes_ready() == 2);
  std::vector<float> w2 = w;
  w2[2] = 0.0f;
  CHECK(cv::norm(r.read_height(), cpu_synth(full, w2).height, cv::NORM_INF) < 1e-5);
  r.upload_mode(2, layer(2));
  CHECK(r.modes_ready() == 3);
  const CpuSynth c = cpu_synth(full, w);
  CHECK(cv::norm(r.read_height(), c.height, cv::NORM_INF) < 1e-5);
  CHECK(cv::norm(r.read_texture(), c.texture, cv::NORM_INF) < 1e-5);
  CHECK_THROWS_AS(r.upload_mode(3, layer(0)), hf::Error);
  CHECK_THROWS_AS(r.upload_mode(0, cv::Mat(16, 16, CV_32FC4)), hf::Error);
}

TEST_CASE("face renderer: displaced grid vertices equal base + h * normal on the CPU", "[render]") {
  hf::test::gl();
  for (const bool pn : {false, true}) {
    CAPTURE(pn);
    FaceData d = hf::test::make_test_face(32, 4, 3);
    d.pn_base = pn;
    FaceRenderer r(d);
    const GridData g = hf::test::make_test_grid(d, 4);
    r.set_grid(g);
    CHECK(r.num_grid_triangles() == 18 * 16);
    const std::vector<float> w{0.8f, -1.2f, 2.0f};
    r.set_params(w);
    const CpuSynth c = cpu_synth(d, w);
    const auto v = r.capture_vertices();
    REQUIRE(v.size() == g.triangle.size());
    auto eig = [](const glm::vec3& x) { return Eigen::Vector3f(x.x, x.y, x.z); };
    float worst = 0, worst_off_flat = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      const glm::ivec3 t = d.triangles[g.triangle[i]];
      const glm::vec3 b = g.bary[i];
      const glm::vec3 flat = b.x * c.shape[t.x] + b.y * c.shape[t.y] + b.z * c.shape[t.z];
      glm::vec3 base = flat;
      if (pn) {  // the CPU's PN triangle (geom::base_and_normal's)
        const Eigen::Vector3f P[3] = {eig(c.shape[t.x]), eig(c.shape[t.y]), eig(c.shape[t.z])};
        const Eigen::Vector3f N[3] = {eig(c.normals[t.x]), eig(c.normals[t.y]),
                                      eig(c.normals[t.z])};
        const Eigen::Vector3f q = hf::geom::pn_triangle_point(P, N, eig(b));
        base = glm::vec3(q.x(), q.y(), q.z());
      }
      worst_off_flat = std::max(worst_off_flat, glm::length(base - flat));
      const glm::vec3 n =
          glm::normalize(b.x * c.normals[t.x] + b.y * c.normals[t.y] + b.z * c.normals[t.z]);
      const float h = bilinear(c.height, g.uv[i].x * d.image_size, g.uv[i].y * d.image_size);
      worst = std::max(worst, glm::length(v[i] - (base + h * n)));
    }
    CHECK(worst < 1e-3f);  // mm, on a face of ~70 mm
    // The PN patches of this sphere cap stand off its flat triangles.
    if (pn) CHECK(worst_off_flat > 0.5f);
  }
}

TEST_CASE("face renderer: masked texels get the per-texel affine substitute", "[render]") {
  hf::test::gl();
  FaceData d = hf::test::make_test_face(32, 4, 2);
  d.mask = cv::Mat::zeros(32, 32, CV_8UC1);
  cv::rectangle(d.mask, cv::Rect(12, 12, 8, 8), cv::Scalar(255), cv::FILLED);
  d.substitute = cv::Mat(32, 32, CV_32FC4, cv::Scalar(0, 0, 0, 1));
  d.substitute_height = cv::Mat::zeros(32, 32, CV_32FC1);
  d.substitute.setTo(cv::Scalar(0.1, 0.2, 0.3, 0.25), d.mask);
  d.substitute_height.setTo(cv::Scalar(-3.0), d.mask);
  FaceRenderer r(d);
  const std::vector<float> w{1.0f, -1.0f};
  r.set_params(w);
  const CpuSynth c = cpu_synth(d, w);
  const cv::Mat h = r.read_height(), t = r.read_texture();
  cv::Mat unmasked = d.mask == 0;
  double worst_unmasked;
  cv::minMaxLoc(cv::abs(h - c.height), nullptr, &worst_unmasked, nullptr, nullptr, unmasked);
  CHECK(worst_unmasked < 1e-5);  // unmasked texels untouched
  CHECK(h.at<float>(15, 16) == Approx(c.height.at<float>(15, 16) - 3.0f).margin(1e-4));
  const cv::Vec3f expect = 0.25f * c.texture.at<cv::Vec3f>(15, 16) + cv::Vec3f(0.1f, 0.2f, 0.3f);
  CHECK(cv::norm(t.at<cv::Vec3f>(15, 16) - expect) < 1e-5);
  REQUIRE(r.mask_texture() != nullptr);
}

TEST_CASE("face renderer: moving a parameter changes the rendered pixels", "[render]") {
  hf::test::gl();
  const FaceData d = hf::test::make_test_face(32, 4, 3);
  FaceRenderer r(d);
  r.set_grid(hf::test::make_test_grid(d, 8));
  const int n = 128;
  Texture color = Texture::make_2d(n, n, GL_RGBA8);
  Renderbuffer depth(n, n, GL_DEPTH_COMPONENT24);
  Framebuffer fb;
  fb.attach_color(0, color);
  fb.attach_depth(depth);
  fb.check_complete();
  const glm::mat4 view = glm::lookAt(glm::vec3(0, 0, 200), glm::vec3(0, 0, 50), glm::vec3(0, 1, 0));
  const glm::mat4 proj = glm::perspective(glm::radians(35.0f), 1.0f, 10.0f, 1000.0f);
  auto render = [&](const std::vector<float>& w, Shading s) {
    r.set_params(w);
    r.update();
    fb.bind();
    glViewport(0, 0, n, n);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    DrawOptions o;
    o.shading = s;
    r.draw(proj * view, glm::mat4(1.0f), view, o);
    return read_pixels(fb.id(), 0, 0, 0, n, n, CV_8UC4);
  };
  const cv::Mat a = render({0, 0, 0}, Shading::Textured);
  const cv::Mat b = render({2.0f, 0, 0}, Shading::Textured);
  const cv::Mat a2 = render({0, 0, 0}, Shading::Textured);
  cv::Mat lit;
  cv::extractChannel(a, lit, 0);
  CHECK(cv::countNonZero(lit) > n * n / 8);   // the face is on screen
  CHECK(cv::norm(a, a2, cv::NORM_INF) == 0);  // deterministic
  cv::Mat changed = cv::abs(a - b);
  cv::cvtColor(changed, changed, cv::COLOR_BGRA2GRAY);
  CHECK(cv::countNonZero(changed > 8) > 100);
}

TEST_CASE("face renderer: rejects inconsistent models with a message", "[render]") {
  hf::test::gl();
  FaceData d = hf::test::make_test_face(16, 3, 2);
  d.height_modes.pop_back();
  CHECK_THROWS_AS(FaceRenderer(d), hf::Error);
  d = hf::test::make_test_face(16, 3, 2);
  d.triangles.push_back({0, 1, 99});
  CHECK_THROWS_WITH(FaceRenderer(d), Catch::Contains("landmark 99"));
}

TEST_CASE("face renderer: automatic LOD grows with screen size and stays in 1..64", "[render]") {
  CHECK(auto_lod(20.0f, 0.01f) == 1);
  CHECK(auto_lod(20.0f, 3.0f) == 10);
  CHECK(auto_lod(20.0f, 1000.0f) == 64);
  CHECK(auto_lod(20.0f, 2.0f) < auto_lod(20.0f, 4.0f));
}
