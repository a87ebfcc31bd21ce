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

Pose pose_from(const Eigen::Vector3f& ypr, const Eigen::Vector3f& t) {
  const float deg = kPi / 180.f;
  Pose pose;
  pose.R = (Eigen::AngleAxisf(ypr[0] * deg, Eigen::Vector3f::UnitY()) *
            Eigen::AngleAxisf(ypr[1] * deg, Eigen::Vector3f::UnitX()) *
            Eigen::AngleAxisf(ypr[2] * deg, Eigen::Vector3f::UnitZ()))
               .toRotationMatrix();
  pose.t = t;
  return pose;
}

Eigen::Vector3f yaw_pitch_roll_deg(const Eigen::Matrix3f& R) {
  return Eigen::Vector3f(std::atan2(R(0, 2), R(2, 2)), std::asin(std::clamp(-R(1, 2), -1.f, 1.f)),
                         std::atan2(R(1, 0), R(1, 1))) *
         (180.f / kPi);
}

Rig make_rig(const Head& head) {
  const Anatomy& an = head.anatomy;
  const int nv = head.V.rows();
  Rig rig;
  rig.jaw_axis_yz = an.jaw_axis_yz;
  rig.jaw_weight.resize(nv);
  rig.smile = rig.frown = rig.pucker = rig.brow_raise = rig.blink_right = rig.blink_left =
      rig.lip_press = MatX3f::Zero(nv, 3);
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
    // the mouth corners, fading into the neck and toward the ears. The split
    // fades toward the corners as 1 - u^2 (u: the distance from the mouth's
    // middle over its half width), so the opening is lens-shaped and the
    // lips stay joined at the commissures, as a real mouth opens: a split
    // that kept most of its strength up to the corners tore the commissure
    // apart, and the opening's lateral end became a straight vertical edge,
    // as tall as the opening there, with no corner on it.
    float yl = polyline_y_at(an.lip_line, p.x());
    float hard = head.jaw_side[i];
    float soft = smoothstep(-4.f, 14.f, yl - p.y());
    const float u = std::min(std::abs(p.x() - mc.x()) / hw, 1.f);
    float lateral = u * u;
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

    // Lip press: each lip slides toward the lip line and rolls back into the
    // mouth, so the red of the lips narrows (the lower lip a little more).
    {
      const float dy = p.y() - yl;
      const float lat_mouth = 1.f - smoothstep(hw - 6.f, hw + 4.f, std::abs(p.x() - mc.x()));
      const float w = lat_mouth * front;
      if (hard < 0.5f) {
        float wu = smoothstep(-1.f, 1.f, dy) * (1.f - smoothstep(5.f, 12.f, dy)) * w;
        rig.lip_press.row(i) = (wu * Eigen::Vector3f(0.f, -3.2f, -2.6f)).transpose();
      } else {
        float wl = smoothstep(-1.f, 1.f, -dy) * (1.f - smoothstep(6.f, 14.f, -dy)) * w;
        rig.lip_press.row(i) = (wl * Eigen::Vector3f(0.f, 4.0f, -3.0f)).transpose();
      }
    }

    // Blink: the upper lid slides down onto the slit, the lower lid rises a little.
    for (int k = 0; k < 2; ++k) {
      const Polyline2& l = slit[k];
      float x0 = l.front().x(), x1 = l.back().x();
      float lat =
          smoothstep(x0 - 5.f, x0 + 2.f, p.x()) * (1.f - smoothstep(x1 - 2.f, x1 + 5.f, p.x()));
      float dy = p.y() - polyline_y_at(l, p.x());
      float up = smoothstep(0.f, 4.f, dy) * (1.f - smoothstep(6.f, 12.f, dy));
      float lo = smoothstep(0.f, 2.f, -dy) * (1.f - smoothstep(4.f, 9.f, -dy));
      Eigen::Vector3f d =
          lat * front *
          (up * Eigen::Vector3f(0.f, -2.0f, -0.4f) + lo * Eigen::Vector3f(0.f, 0.6f, 0.f));
      (k == 0 ? rig.blink_right : rig.blink_left).row(i) = d.transpose();
    }
  }
  return rig;
}

namespace {

std::vector<FrameState> make_gentle(int frames, std::uint64_t seed) {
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
  const float amp_max[6] = {3.0f, 2.0f, 1.5f,
                            2.5f, 2.0f, 2.5f};  // yaw, pitch, roll (deg); tx, ty, tz (mm)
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
    out[f].pose = pose_from({m[0], m[1], m[2]}, {m[3], m[4], m[5]});
  }
  return out;
}

// A curve through keys (time in s, value), eased between them by a half
// cosine: at rest on each key, fastest half-way, so keys close in time make
// fast moments. Holds the first and last values outside.
class KeyCurve {
 public:
  void add(float t, float v) {
    if (!keys_.empty() && t <= keys_.back().first) t = keys_.back().first + 1e-3f;
    keys_.emplace_back(t, v);
  }
  float last_time() const { return keys_.empty() ? 0.f : keys_.back().first; }
  float last_value() const { return keys_.empty() ? 0.f : keys_.back().second; }
  float operator()(float t) const {
    if (keys_.empty()) return 0.f;
    if (t <= keys_.front().first) return keys_.front().second;
    for (size_t k = 1; k < keys_.size(); ++k)
      if (t <= keys_[k].first) {
        const auto& [t0, v0] = keys_[k - 1];
        const auto& [t1, v1] = keys_[k];
        float s = (t - t0) / (t1 - t0);
        return v0 + (v1 - v0) * 0.5f * (1.f - std::cos(kPi * s));
      }
    return keys_.back().second;
  }

 private:
  std::vector<std::pair<float, float>> keys_;
};

std::vector<FrameState> make_real(int frames, std::uint64_t seed, double fps) {
  Rng rng(mix64(seed, 0x7265616Cull));  // "real"
  auto U = [&](double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); };
  const float duration = static_cast<float>(std::max(frames - 1, 1) / fps);

  // Jaw and lips: speech phrases (syllables at 3.5-5.5 Hz, 1-6 degrees), wide openings
  // (the second event is always one, so even a 4 s sequence has one), and
  // pauses with the lips pressed.
  KeyCurve jaw, press;
  jaw.add(0.f, 0.f);
  press.add(0.f, 0.f);
  float t = U(0.15, 0.3);
  jaw.add(t, 0.f);
  press.add(t, 0.f);
  // A wide opening is also due once speech has gone on for 3 s without one:
  // long sequences keep their fast moments (inter-frame skin motion at 1024
  // px, 99th percentile: 14.0-14.8 px on some 300-335 frame seeds without
  // it, at least 15 px in a real capture).
  float last_wide = 0.f;
  for (int event = 0; t < duration + 0.5f; ++event) {
    const bool chance = event > 1 && rng.uniform() < 0.3;  // drawn whenever event > 1
    const bool wide = event == 1 || chance || (event > 1 && t - last_wide > 3.f);
    if (wide) {
      const float open = U(0.18, 0.32), hold = U(0.15, 0.6), close = U(0.22, 0.4);
      const float amp = U(2.35, 2.7);
      jaw.add(t + open, amp);
      jaw.add(t + open + hold, amp * U(0.9, 1.0));
      t += open + hold + close;
      jaw.add(t, U(0.0, 0.15));
      last_wide = t;
    } else {
      const float rate = U(3.5, 5.5), phrase = U(0.8, 2.0);
      const float end = t + phrase;
      while (t < end) {
        const float syllable = 1.f / rate * U(0.75, 1.3);
        jaw.add(t + 0.5f * syllable, U(0.1, 0.6));
        t += syllable;
        jaw.add(t, U(0.0, 0.12));
      }
    }
    press.add(jaw.last_time(), 0.f);
    // A pause: the jaw closes; half the pauses press the lips together.
    const float pause = U(0.15, 0.6);
    jaw.add(t + 0.08f, 0.f);
    const bool pressed = rng.uniform() < 0.5;
    press.add(t + 0.5f * pause, pressed ? U(0.7, 1.0) : 0.f);
    t += pause;
    press.add(t, 0.f);
    jaw.add(t, 0.f);
  }

  // Expressions: bumps of 0.3-0.8 s every 1-3 s, each on its own clock.
  auto bumps = [&](float gap_lo, float gap_hi, float w_lo, float w_hi, float a_lo, float a_hi) {
    KeyCurve c;
    c.add(0.f, 0.f);
    float u = U(0.2, gap_lo);
    while (u < duration + 1.f) {
      const float w = U(w_lo, w_hi);
      c.add(u, 0.f);
      c.add(u + 0.5f * w, U(a_lo, a_hi));
      c.add(u + w, 0.f);
      u += w + U(gap_lo, gap_hi);
    }
    return c;
  };
  const KeyCurve smile = bumps(0.8, 2.5, 0.4, 1.2, 0.5, 1.0);
  const KeyCurve frown = bumps(1.5, 3.5, 0.3, 0.8, 0.4, 0.9);
  const KeyCurve pucker = bumps(1.5, 4.0, 0.3, 0.7, 0.5, 1.0);
  const KeyCurve brow = bumps(0.8, 2.5, 0.3, 0.8, 0.5, 1.0);
  const KeyCurve blink = bumps(1.2, 4.0, 0.2, 0.3, 1.0, 1.0);
  const KeyCurve wink = bumps(3.0, 6.0, 0.25, 0.35, 0.8, 1.0);

  // Head: a slow drift through keys about a quarter of the sequence apart
  // (0.6-2.5 s), some reached fast (0.25-0.45 s), mostly within half the
  // range; the keys nearest 30 % and 72 % of the sequence reach past +-10.5
  // degrees (+-15.5 mm) on opposite sides, so every sequence covers the
  // range; a small tremor on top.
  const float big[6] = {13.f, 12.f, 12.f,
                        17.f, 16.f, 17.f};  // yaw, pitch, roll (deg); tx, ty, tz (mm)
  const float reach[6] = {10.5f, 10.5f, 10.5f, 15.5f, 15.5f, 15.5f};
  KeyCurve head[6];
  float tremor_a[6], tremor_f[6], tremor_p[6];
  for (int k = 0; k < 6; ++k) {
    std::vector<float> times, values;
    const float base = std::clamp(duration / 4.f, 0.6f, 2.5f);
    for (float u = U(0.15, 0.5); u < duration + 1.f;) {
      u += rng.uniform() < 0.2 ? U(0.25, 0.45) : base * U(0.7, 1.3);
      times.push_back(u);
      values.push_back(U(-0.5, 0.5) * big[k]);
    }
    const float sign = rng.uniform() < 0.5 ? -1.f : 1.f;
    auto nearest = [&](float at) {
      size_t best = 0;
      for (size_t i = 1; i < times.size(); ++i)
        if (std::abs(times[i] - at) < std::abs(times[best] - at)) best = i;
      return best;
    };
    const size_t a = nearest(U(0.22, 0.38) * duration);
    size_t b = nearest(U(0.64, 0.8) * duration);
    if (b == a) b = std::min(a + 1, times.size() - 1);
    values[a] = sign * U(reach[k], big[k]);
    values[b] = -sign * U(reach[k], big[k]);
    head[k].add(0.f, 0.f);
    for (size_t i = 0; i < times.size(); ++i) head[k].add(times[i], values[i]);
    tremor_a[k] = 0.1f * U(0.5, 1.0);
    tremor_f[k] = U(1.5, 4.0);
    tremor_p[k] = U(0.0, 2.0 * kPi);
  }

  std::vector<FrameState> out(frames);
  for (int f = 0; f < frames; ++f) {
    const float tf = static_cast<float>(f / fps);
    Expression& e = out[f].expression;
    e.jaw = std::max(jaw(tf), 0.f);
    e.lip_press = std::max(press(tf), 0.f) * (1.f - smoothstep(0.05f, 0.2f, e.jaw));
    e.smile = smile(tf);
    e.frown = frown(tf);
    e.pucker = pucker(tf) * (1.f - smoothstep(0.3f, 1.0f, e.jaw));
    e.brow_raise = brow(tf);
    e.blink_left = std::min(1.f, blink(tf));
    e.blink_right = std::min(1.f, blink(tf) + wink(tf));
    float m[6];
    for (int k = 0; k < 6; ++k)
      m[k] = head[k](tf) + tremor_a[k] * (std::sin(2.f * kPi * tremor_f[k] * tf + tremor_p[k]) -
                                          std::sin(tremor_p[k]));
    out[f].pose = pose_from({m[0], m[1], m[2]}, {m[3], m[4], m[5]});
  }
  if (frames > 0) out[0] = FrameState{};  // frame 0 is the neutral rest pose
  return out;
}

}  // namespace

std::vector<FrameState> make_performance(int frames, std::uint64_t seed, PerformanceKind kind,
                                         double fps) {
  return kind == PerformanceKind::Real ? make_real(frames, seed, fps) : make_gentle(frames, seed);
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
         e.pucker * rig.pucker.row(i).transpose() +
         e.brow_raise * rig.brow_raise.row(i).transpose() +
         e.blink_right * rig.blink_right.row(i).transpose() +
         e.blink_left * rig.blink_left.row(i).transpose() +
         e.lip_press * rig.lip_press.row(i).transpose();
    out.row(i) = state.pose.apply(p).transpose();
  }
  return out;
}

}  // namespace hf::synth
