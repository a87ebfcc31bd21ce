// Expressions, their timing, and the deformation of the head (performance.h).
#include "model/synth/performance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/synth/random.h"

namespace hf::synth {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float gauss2(const Eigen::Vector2f& d, float sx, float sy) {
  return std::exp(-0.5f * (d.x() * d.x() / (sx * sx) + d.y() * d.y() / (sy * sy)));
}

// Raised-cosine bump centred at c with half-width w (C1-smooth, compact).
float bump(float t, float c, float w) {
  float d = (t - c) / w;
  if (d <= -1.f || d >= 1.f) return 0.f;
  return 0.5f * (1.f + std::cos(kPi * d));
}

// A brow line over the whole forehead, increasing in x: right brow outer to
// inner, then left brow inner to outer.
Polyline2 brow_line(const Anatomy& a) {
  Polyline2 l(a.brow[0].rbegin(), a.brow[0].rend());
  l.insert(l.end(), a.brow[1].begin(), a.brow[1].end());
  return l;
}

Polyline2 sorted_by_x(Polyline2 l) {
  std::sort(l.begin(), l.end(), [](const auto& p, const auto& q) { return p.x() < q.x(); });
  return l;
}

}  // namespace

Rig make_rig(const Head& head) {
  const Anatomy& an = head.anatomy;
  const int nv = head.V.rows();
  Rig rig;
  rig.jaw_axis_yz = an.jaw_axis_yz;
  rig.jaw_weight.resize(nv);
  rig.smile = rig.frown = rig.pucker = rig.brow_raise = rig.blink_right = rig.blink_left =
      MatX3f::Zero(nv, 3);
  const Polyline2 brows = brow_line(an);
  const Polyline2 slit[2] = {sorted_by_x(an.eye_slit[0]), sorted_by_x(an.eye_slit[1])};
  const Eigen::Vector2f corner[2] = {an.lip_line.front(), an.lip_line.back()};
  const Eigen::Vector2f mc = an.mouth_center;
  const float hw = an.mouth_half_width;

  for (int i = 0; i < nv; ++i) {
    Eigen::Vector3f p = head.V.row(i);
    Eigen::Vector2f xy(p.x(), p.y());
    float front = smoothstep(0.f, 40.f, p.z());
    float theta = std::abs(std::atan2(p.x(), p.z())) * 180.f / kPi;

    // Jaw: hard split between the lips, a soft stretch of the cheeks beyond
    // the mouth corners, fading into the neck and toward the ears.
    float yl = polyline_y_at(an.lip_line, p.x());
    float hard = head.jaw_side[i];
    float soft = smoothstep(-4.f, 14.f, yl - p.y());
    float lateral = smoothstep(hw - 3.f, hw + 6.f, std::abs(p.x() - mc.x()));
    float side = hard + (soft - hard) * lateral;
    // The mandible ends in front of the ear: nothing behind z ~ 0 follows it.
    float fade = smoothstep(-108.f, -68.f, p.y()) * smoothstep(-5.f, 35.f, p.z()) *
                 (1.f - 0.5f * smoothstep(40.f, 75.f, theta));
    rig.jaw_weight[i] = side * fade;

    // Smile: corners up, out and back; the cheeks bulge up.
    Eigen::Vector3f s(0, 0, 0), fr(0, 0, 0);
    for (int k = 0; k < 2; ++k) {
      float sign = k == 0 ? -1.f : 1.f;
      float g = gauss2(xy - corner[k], 11.f, 10.f) * front;
      s += g * Eigen::Vector3f(5.f * sign, 4.5f, -2.5f);
      float gc = gauss2(xy - (corner[k] + Eigen::Vector2f(sign * 12.f, 24.f)), 15.f, 12.f) * front;
      s += gc * Eigen::Vector3f(sign * 0.8f, 2.5f, 2.0f);
      // Frown: corners down and a little in; the inner brows knit.
      float gf = gauss2(xy - corner[k], 10.f, 9.f) * front;
      fr += gf * Eigen::Vector3f(-sign * 1.0f, -3.5f, -0.5f);
      Eigen::Vector2f inner_brow = an.brow[k].front();
      float gb = gauss2(xy - inner_brow, 12.f, 9.f) * front;
      fr += gb * Eigen::Vector3f(-sign * 2.0f, -2.5f, 0.8f);
    }
    rig.smile.row(i) = s.transpose();
    rig.frown.row(i) = fr.transpose();

    // Pucker: the lips push forward and gather toward the centre.
    {
      Eigen::Vector2f d = xy - mc;
      float g = gauss2(d, 17.f, 11.f) * front;
      rig.pucker.row(i) = (g * Eigen::Vector3f(-0.3f * d.x(), -0.12f * d.y(), 6.f)).transpose();
    }

    // Brow raise: the brows and forehead slide up, less toward the hairline,
    // fading out above the eyelids.
    {
      float yb = polyline_y_at(brows, p.x());
      float w = smoothstep(yb - 13.f, yb - 1.f, p.y()) *
                (1.f - 0.55f * smoothstep(yb + 8.f, yb + 40.f, p.y())) *
                std::exp(-0.5f * p.x() * p.x() / (48.f * 48.f)) * front;
      rig.brow_raise.row(i) = (w * Eigen::Vector3f(0.f, 5.5f, 0.6f)).transpose();
    }

    // Blink: the upper lid slides down onto the slit, the lower lid rises a little.
    for (int k = 0; k < 2; ++k) {
      const Polyline2& l = slit[k];
      float x0 = l.front().x(), x1 = l.back().x();
      float lat = smoothstep(x0 - 5.f, x0 + 2.f, p.x()) * (1.f - smoothstep(x1 - 2.f, x1 + 5.f, p.x()));
      float dy = p.y() - polyline_y_at(l, p.x());
      float up = smoothstep(0.f, 4.f, dy) * (1.f - smoothstep(6.f, 12.f, dy));
      float lo = smoothstep(0.f, 2.f, -dy) * (1.f - smoothstep(4.f, 9.f, -dy));
      Eigen::Vector3f d = lat * front * (up * Eigen::Vector3f(0.f, -2.0f, -0.4f) +
                                         lo * Eigen::Vector3f(0.f, 0.6f, 0.f));
      (k == 0 ? rig.blink_right : rig.blink_left).row(i) = d.transpose();
    }
  }
  return rig;
}

std::vector<FrameState> make_performance(int frames, std::uint64_t seed) {
  Rng rng(mix64(seed, 0x7065726Full));  // "perf"
  struct Bump {
    float c, w, a;
  };
  auto jitter = [&](std::vector<Bump> bumps) {
    for (auto& b : bumps) {
      b.c += static_cast<float>(rng.uniform(-0.03, 0.03));
      b.a *= static_cast<float>(rng.uniform(0.85, 1.1));
      b.c = std::max(b.c, b.w + 0.02f);  // frame 0 stays neutral
    }
    return bumps;
  };
  const std::vector<Bump> jaw = jitter({{0.32f, 0.16f, 1.0f}, {0.78f, 0.12f, 0.55f}});
  const std::vector<Bump> smile = jitter({{0.16f, 0.12f, 1.0f}, {0.62f, 0.14f, 0.7f}});
  const std::vector<Bump> frown = jitter({{0.48f, 0.10f, 0.8f}});
  const std::vector<Bump> pucker = jitter({{0.90f, 0.08f, 0.9f}});
  const std::vector<Bump> brow = jitter({{0.25f, 0.12f, 0.9f}, {0.70f, 0.10f, 0.6f}});
  const std::vector<Bump> blink = jitter({{0.42f, 0.04f, 1.0f}, {0.86f, 0.04f, 1.0f}});
  const std::vector<Bump> wink = jitter({{0.56f, 0.04f, 0.9f}});
  auto eval = [](const std::vector<Bump>& bs, float t) {
    float s = 0.f;
    for (const auto& b : bs) s += b.a * bump(t, b.c, b.w);
    return std::min(s, 1.f);
  };
  // Head motion: a few sinusoids per axis, zero at frame 0.
  float amp[6], freq[6], phase[6];
  const float amp_max[6] = {3.0f, 2.0f, 1.5f, 2.5f, 2.0f, 2.5f};  // yaw, pitch, roll (deg); tx, ty, tz (mm)
  for (int k = 0; k < 6; ++k) {
    amp[k] = amp_max[k] * static_cast<float>(rng.uniform(0.6, 1.0));
    freq[k] = static_cast<float>(rng.uniform(0.5, 1.3));
    phase[k] = static_cast<float>(rng.uniform(0.0, 2.0 * std::numbers::pi));
  }
  std::vector<FrameState> out(frames);
  for (int f = 0; f < frames; ++f) {
    float t = frames > 1 ? static_cast<float>(f) / static_cast<float>(frames - 1) : 0.f;
    Expression& e = out[f].expression;
    e.jaw = eval(jaw, t);
    e.smile = eval(smile, t);
    e.frown = eval(frown, t);
    e.pucker = eval(pucker, t);
    e.brow_raise = eval(brow, t);
    e.blink_right = std::min(1.f, eval(blink, t) + eval(wink, t));
    e.blink_left = eval(blink, t);
    float m[6];
    for (int k = 0; k < 6; ++k)
      m[k] = amp[k] * (std::sin(2.f * kPi * freq[k] * t + phase[k]) - std::sin(phase[k]));
    const float deg = kPi / 180.f;
    Pose& pose = out[f].pose;
    pose.R = (Eigen::AngleAxisf(m[0] * deg, Eigen::Vector3f::UnitY()) *
              Eigen::AngleAxisf(m[1] * deg, Eigen::Vector3f::UnitX()) *
              Eigen::AngleAxisf(m[2] * deg, Eigen::Vector3f::UnitZ()))
                 .toRotationMatrix();
    pose.t = Eigen::Vector3f(m[3], m[4], m[5]);
  }
  return out;
}

MatX3f deform(const Head& head, const Rig& rig, const FrameState& state) {
  const Expression& e = state.expression;
  const int nv = head.V.rows();
  MatX3f out(nv, 3);
  const float max_rad = rig.jaw_max_deg * kPi / 180.f * e.jaw;
  for (int i = 0; i < nv; ++i) {
    Eigen::Vector3f p = head.V.row(i);
    // Jaw: rotate about the x-parallel axis through (y, z) = jaw_axis_yz;
    // opening turns the chin down and back.
    float a = max_rad * rig.jaw_weight[i];
    if (a != 0.f) {
      float y = p.y() - rig.jaw_axis_yz.x(), z = p.z() - rig.jaw_axis_yz.y();
      float c = std::cos(a), s = std::sin(a);
      p.y() = y * c - z * s + rig.jaw_axis_yz.x();
      p.z() = y * s + z * c + rig.jaw_axis_yz.y();
    }
    p += e.smile * rig.smile.row(i).transpose() + e.frown * rig.frown.row(i).transpose() +
         e.pucker * rig.pucker.row(i).transpose() + e.brow_raise * rig.brow_raise.row(i).transpose() +
         e.blink_right * rig.blink_right.row(i).transpose() +
         e.blink_left * rig.blink_left.row(i).transpose();
    out.row(i) = state.pose.apply(p).transpose();
  }
  return out;
}

}  // namespace hf::synth
