// The procedural skin material (skin.h).
#include "model/synth/skin.h"

#include <algorithm>
#include <cmath>

#include "model/synth/random.h"

namespace hf::synth {
namespace {

float fade(float t) { return t * t * t * (t * (t * 6.f - 15.f) + 10.f); }

Eigen::Vector3f lerp(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t) {
  return a + (b - a) * t;
}

}  // namespace

SkinMaterial::SkinMaterial(const Anatomy& anatomy, std::uint64_t seed) : an_(anatomy), seed_(seed) {
  Rng rng(mix64(seed, 0x736B696Eull));  // "skin"
  for (int t = 0; t < 4; ++t) {
    for (int i = 0; i < 256; ++i) {
      perm_[t][i] = static_cast<std::uint8_t>(i);
      value_[t][i] = static_cast<float>(rng.uniform());
    }
    for (int i = 255; i > 0; --i) std::swap(perm_[t][i], perm_[t][rng.below(i + 1)]);
    for (int i = 0; i < 256; ++i) perm_[t][256 + i] = perm_[t][i];
  }
  for (int k = 0; k < 2; ++k) {
    eye_sorted_[k] = an_.eye_slit[k];
    std::sort(eye_sorted_[k].begin(), eye_sorted_[k].end(),
              [](const auto& a, const auto& b) { return a.x() < b.x(); });
  }
  // A few strong features (moles) a tracker can lock onto, on the cheeks,
  // forehead, temples and jaw; placed on the frontal surface by a cylinder.
  const float spots[][2] = {{-38, -8}, {33, -18},  {-22, 72}, {28, 66}, {-55, 20},
                            {52, 28},  {-30, -55}, {20, -62}, {8, 20},  {-8, 80}};
  for (auto& s : spots) {
    float x = s[0] + static_cast<float>(rng.uniform(-4, 4));
    float y = s[1] + static_cast<float>(rng.uniform(-4, 4));
    // Rough z on the face surface: a radius ~100 mm around the axis.
    float z = std::sqrt(std::max(0.f, 100.f * 100.f - x * x));
    moles_.push_back({{x, y, z},
                      static_cast<float>(rng.uniform(1.3, 2.4)),
                      static_cast<float>(rng.uniform(0.45, 0.7))});
  }
}

float SkinMaterial::noise(const Eigen::Vector3f& p, int t) const {
  float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  int ix = static_cast<int>(fx) & 255, iy = static_cast<int>(fy) & 255,
      iz = static_cast<int>(fz) & 255;
  float u = fade(p.x() - fx), v = fade(p.y() - fy), w = fade(p.z() - fz);
  const auto& P = perm_[t];
  const auto& Vt = value_[t];
  auto val = [&](int x, int y, int z) { return Vt[P[P[P[x] + y] + z]]; };
  int x1 = (ix + 1) & 255, y1 = (iy + 1) & 255, z1 = (iz + 1) & 255;
  float c00 = val(ix, iy, iz) + u * (val(x1, iy, iz) - val(ix, iy, iz));
  float c10 = val(ix, y1, iz) + u * (val(x1, y1, iz) - val(ix, y1, iz));
  float c01 = val(ix, iy, z1) + u * (val(x1, iy, z1) - val(ix, iy, z1));
  float c11 = val(ix, y1, z1) + u * (val(x1, y1, z1) - val(ix, y1, z1));
  float c0 = c00 + v * (c10 - c00), c1 = c01 + v * (c11 - c01);
  return c0 + w * (c1 - c0);
}

float SkinMaterial::fbm(Eigen::Vector3f p, int octaves, int table) const {
  float s = 0.f, a = 0.5f, norm = 0.f;
  for (int o = 0; o < octaves; ++o) {
    s += a * noise(p, table);
    norm += a;
    a *= 0.5f;
    p = 2.03f * p + Eigen::Vector3f(17.3f, 5.1f, 11.7f);
  }
  return s / norm;
}

Eigen::Vector3f SkinMaterial::skin(const Eigen::Vector3f& p, float fp) const {
  // How much of a feature of size s (mm) the footprint resolves.
  auto resolved = [fp](float s) { return smoothstep(1.2f * fp, 2.5f * fp, s); };
  Eigen::Vector3f c(0.86f, 0.66f, 0.55f);
  // Low-frequency tone and redness variation.
  float tone = fbm(p * (1.f / 30.f), 2, 0) - 0.5f;
  float red = noise(p * (1.f / 18.f) + Eigen::Vector3f(40, 40, 40), 1) - 0.5f;
  c *= 1.f + 0.16f * tone;
  c += Eigen::Vector3f(0.06f, -0.02f, -0.02f) * red;
  // Redder cheeks and nose.
  Eigen::Vector2f xy(p.x(), p.y());
  // (Gaussians cut at 3.5 sigma: exp is the costliest call here.)
  auto gauss = [&](Eigen::Vector2f c0, float sigma) {
    float d2 = (xy - c0).squaredNorm() / (2 * sigma * sigma);
    return d2 > 6.f ? 0.f : std::exp(-d2);
  };
  float cheeks = gauss({-36.f, 2.f}, 16.f) + gauss({36.f, 2.f}, 16.f) +
                 0.8f * gauss({an_.nose_tip.x(), an_.nose_tip.y()}, 9.f);
  c += cheeks * Eigen::Vector3f(0.04f, -0.05f, -0.03f);
  // Blotches and pores.
  c *= 1.f + 0.22f * (fbm(p * (1.f / 7.f), 2, 2) - 0.5f);
  if (float a = resolved(0.7f); a > 0.f) c *= 1.f + a * 0.16f * (noise(p * (1.f / 0.7f), 3) - 0.5f);

  // Freckles: at most one spot per lattice cell, in two offset lattices.
  auto freckles = [&](float cell, Eigen::Vector3f off, float prob, float rmin, float rmax, int ch) {
    Eigen::Vector3f q = (p + off) / cell;
    int ix = static_cast<int>(std::floor(q.x())), iy = static_cast<int>(std::floor(q.y())),
        iz = static_cast<int>(std::floor(q.z()));
    if (hash01(seed_, ix, iy, iz, ch) > prob) return 0.f;
    Eigen::Vector3f centre(ix + 0.3f + 0.4f * hash01(seed_, ix, iy, iz, ch + 1),
                           iy + 0.3f + 0.4f * hash01(seed_, ix, iy, iz, ch + 2),
                           iz + 0.3f + 0.4f * hash01(seed_, ix, iy, iz, ch + 3));
    float r = (rmin + (rmax - rmin) * hash01(seed_, ix, iy, iz, ch + 4)) / cell;
    float d = (q - centre).norm();
    float dark = 0.25f + 0.3f * hash01(seed_, ix, iy, iz, ch + 5);
    return dark * resolved(2.f * r * cell) * (1.f - smoothstep(0.55f * r, r, d));
  };
  float fr = std::max(freckles(6.f, {0, 0, 0}, 0.45f, 0.6f, 1.4f, 10),
                      freckles(4.1f, {1.7f, 2.3f, 0.9f}, 0.3f, 0.4f, 0.9f, 20));
  c = lerp(c, Eigen::Vector3f(0.55f, 0.36f, 0.26f), fr);
  for (const auto& m : moles_) {
    if (std::abs(p.x() - m.c.x()) > m.r || std::abs(p.y() - m.c.y()) > m.r) continue;
    float d = (p - m.c).norm();
    if (d < m.r)
      c = lerp(c, Eigen::Vector3f(0.30f, 0.19f, 0.14f),
               m.dark * (1.f - smoothstep(0.6f * m.r, m.r, d)));
  }

  // Stubble below the nose, around the mouth, on the chin and jaw.
  // Its upper edge runs from under the nose down the cheeks to the jaw's angle.
  float beard_top = -4.f - 0.018f * p.x() * p.x();
  float beard =
      smoothstep(beard_top + 3.f, beard_top - 8.f, p.y()) * smoothstep(-95.f, -70.f, p.y());
  if (beard > 0.f)
    beard *= 1.f - smoothstep(60.f, 78.f, std::abs(std::atan2(p.x(), p.z())) * 57.2958f);
  if (beard > 0.f) {
    // The dots' mean coverage is about 0.25.
    float a = resolved(0.45f);
    float dots =
        0.25f +
        (a > 0.f ? a * (smoothstep(0.55f, 0.8f, noise(p * (1.f / 0.45f), 1)) - 0.25f) : 0.f);
    c = lerp(c, Eigen::Vector3f(0.42f, 0.36f, 0.35f), beard * (0.08f + 0.3f * dots));
  }

  // Lips: the vermilion between borders above and below the lip line.
  float dxm = (p.x() - an_.mouth_center.x()) / (an_.mouth_half_width * 1.02f);
  if (std::abs(dxm) < 1.f) {
    // Vermilion heights taper toward the corners; the upper lip dips at the
    // philtrum (Cupid's bow).
    float d2 = dxm * dxm;
    float yl = polyline_y_at(an_.lip_line, p.x());
    float top = yl + 7.5f * std::pow(1.f - d2, 0.45f) * (1.f - 0.15f * std::exp(-d2 / 0.012f));
    float bottom = yl - 9.0f * std::pow(1.f - d2, 0.6f);
    float lip = smoothstep(top + 0.8f, top - 0.8f, p.y()) *
                smoothstep(bottom - 0.8f, bottom + 0.8f, p.y()) *
                smoothstep(1.f, 0.9f, std::abs(dxm));
    if (lip > 0.f) {
      float lines =
          0.5f + resolved(0.8f) *
                     (noise(Eigen::Vector3f(p.x() / 0.8f, p.y() / 5.f, p.z() / 0.8f), 2) - 0.5f);
      Eigen::Vector3f lc = Eigen::Vector3f(0.70f, 0.36f, 0.37f) * (0.88f + 0.24f * lines);
      c = lerp(c, lc, lip);
    }
    // Where the lips meet: a dark shadowed line.
    c *= 1.f - 0.45f * (1.f - smoothstep(0.4f, 1.2f, std::abs(p.y() - yl))) *
                   smoothstep(1.f, 0.85f, std::abs(dxm));
  }

  // Brows: hair streaks along each brow, thicker at the inner end.
  for (int k = 0; k < 2; ++k) {
    const Polyline2& b = an_.brow[k];
    if (p.y() < b.front().y() - 12.f || p.y() > b.front().y() + 20.f) continue;
    float d = polyline_distance(b, xy);
    if (d > 7.f) continue;
    float along = (xy - b.front()).norm() / (b.back() - b.front()).norm();
    float ht = 5.0f - 2.2f * std::clamp(along, 0.f, 1.f);
    float density = (1.f - smoothstep(0.55f * ht, ht, d)) * smoothstep(1.15f, 0.95f, along) *
                    smoothstep(-0.12f, 0.02f, along);
    Eigen::Vector2f dir = (b.back() - b.front()).normalized();
    float s = (xy - b.front()).dot(dir),
          n = (xy - b.front()).dot(Eigen::Vector2f(-dir.y(), dir.x()));
    float hair =
        0.45f +
        resolved(0.45f) *
            (smoothstep(0.4f, 0.7f, noise(Eigen::Vector3f(s / 3.5f, n / 0.45f, p.z() / 3.f), 3)) -
             0.45f);
    c = lerp(c, Eigen::Vector3f(0.22f, 0.16f, 0.12f), density * (0.5f + 0.45f * hair));
  }

  // Eyes: a dark lash line along each slit and a slight shadow around it.
  for (int k = 0; k < 2; ++k) {
    if (p.y() < an_.eye_slit[k].back().y() - 12.f || p.y() > an_.eye_slit[k].front().y() + 12.f)
      continue;
    float d = polyline_distance(an_.eye_slit[k], xy);
    if (d > 9.f) continue;
    c *= 1.f - 0.12f * (1.f - smoothstep(2.f, 9.f, d));
    c = lerp(c, Eigen::Vector3f(0.12f, 0.08f, 0.08f), 1.f - smoothstep(0.6f, 1.5f, d));
  }
  return c.cwiseMax(0.f).cwiseMin(1.f);
}

Eigen::Vector3f SkinMaterial::inner_mouth(const Eigen::Vector3f& p) const {
  const float n = noise(p * (1.f / 2.f), 1);
  const Eigen::Vector3f cavity = Eigen::Vector3f(0.28f, 0.08f, 0.09f) * (0.7f + 0.6f * n);
  // Teeth and tongue behind the lips, placed by the rest height above the
  // lip line: the upper teeth on the upper half, the lower teeth and the
  // tongue below (they open with the jaw). Gaps between teeth every ~8 mm.
  const float dy = p.y() - polyline_y_at(an_.lip_line, p.x());
  const float mc = 0.5f * (an_.lip_line.front().x() + an_.lip_line.back().x());
  const float hw = 0.5f * (an_.lip_line.back().x() - an_.lip_line.front().x());
  const float ax = std::abs(p.x() - mc);
  if (ax > hw - 1.f) return cavity;
  const float depth = smoothstep(hw - 8.f, hw - 1.f, ax);  // darker toward the corners
  auto tooth = [&](float gum) -> Eigen::Vector3f {
    const float u = (p.x() - mc) / 8.2f + 0.5f;
    const float edge = std::abs(u - std::round(u));  // 0 at a gap between two teeth
    const float gap = 1.f - smoothstep(0.03f, 0.09f, edge);
    Eigen::Vector3f ivory = Eigen::Vector3f(0.88f, 0.84f, 0.74f) * (0.9f + 0.15f * n);
    ivory = ivory * (1.f - 0.55f * gap) + Eigen::Vector3f(0.55f, 0.25f, 0.25f) * gum;
    return ivory * (1.f - 0.6f * depth);
  };
  if (dy > 0.3f && dy < 7.5f) return tooth(smoothstep(6.f, 7.5f, dy));
  if (dy < -0.3f && dy > -6.5f) return Eigen::Vector3f(tooth(smoothstep(-5.f, -6.5f, dy)) * 0.93f);
  if (dy <= -6.5f && dy > -17.f && ax < hw - 4.f) {
    const float t = noise(p * (1.f / 1.2f), 2);
    return Eigen::Vector3f(Eigen::Vector3f(0.66f, 0.30f, 0.31f) *
                           ((0.8f + 0.35f * t) * (1.f - 0.5f * depth)));
  }
  return cavity;
}

}  // namespace hf::synth
