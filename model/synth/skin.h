#pragma once
// The skin's procedural material, defined in the head's own material space:
// a function of the rest-pose position (mm), so it moves with the skin under
// any deformation. Pores, freckles, moles, colour variation, redder cheeks and
// nose, lips, brows, stubble, lash lines, and a dark mouth cavity.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "model/synth/head.h"

namespace hf::synth {

class SkinMaterial {
 public:
  SkinMaterial(const Anatomy& anatomy, std::uint64_t seed);

  // RGB in [0, 1] of the skin at rest position p (mm), band-limited for a
  // sampling footprint of `footprint_mm` (the spacing of the samples that will
  // be averaged into a pixel): detail finer than about twice the footprint is
  // replaced by its mean, so it cannot alias into noise that changes from
  // frame to frame as the skin moves under the pixel grid.
  Eigen::Vector3f skin(const Eigen::Vector3f& p, float footprint_mm) const;
  // Colour of the mouth cavity at rest position p.
  Eigen::Vector3f inner_mouth(const Eigen::Vector3f& p) const;

  // Value noise in [0, 1] at p (in lattice units), one of several tables.
  float noise(const Eigen::Vector3f& p, int table) const;

 private:
  float fbm(Eigen::Vector3f p, int octaves, int table) const;
  std::array<std::uint8_t, 512> perm_[4];
  std::array<float, 256> value_[4];
  Anatomy an_;
  Polyline2 eye_sorted_[2];
  std::uint64_t seed_;
  struct Mole {
    Eigen::Vector3f c;
    float r, dark;
  };
  std::vector<Mole> moles_;
};

}  // namespace hf::synth
