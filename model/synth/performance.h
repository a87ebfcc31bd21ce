#pragma once
// The performance: expression weights and rigid head pose over time, and the
// deformation they make of the rest head. Every expression is a smooth
// displacement field with soft falloffs, defined per vertex of the rest head
// (mm), so every point of the skin keeps its material identity; the jaw is a
// rotation about the temporomandibular axis, split hard at the lip line so the
// mouth really opens.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "model/synth/head.h"

namespace hf::synth {

// Activation of each expression, 0 = neutral, 1 = full. The jaw's 1 is the
// gentle performance's widest opening (Rig::jaw_max_deg); the realistic one
// opens it up to 2.7 times that (about 60 mm between the lips).
struct Expression {
  float jaw = 0, smile = 0, frown = 0, pucker = 0, brow_raise = 0;
  float blink_right = 0, blink_left = 0;
  float lip_press = 0;  // the lips pressed together and rolled in
};

// Rigid head pose: p' = R (p - pivot) + pivot + t, mm.
struct Pose {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
  Eigen::Vector3f pivot = Eigen::Vector3f(0.f, -90.f, -10.f);  // the neck
  Eigen::Vector3f apply(const Eigen::Vector3f& p) const { return R * (p - pivot) + pivot + t; }
};

// The pose of yaw, pitch and roll (degrees: R = Ry(yaw) Rx(pitch) Rz(roll))
// and a translation (mm), and back.
Pose pose_from(const Eigen::Vector3f& yaw_pitch_roll_deg, const Eigen::Vector3f& t);
Eigen::Vector3f yaw_pitch_roll_deg(const Eigen::Matrix3f& R);

struct FrameState {
  Expression expression;
  Pose pose;
};

enum class PerformanceKind {
  // A short, slow performance: smooth curves (sums of raised-cosine bumps
  // with seed-jittered timing and amplitude) for each expression, blinks,
  // and a few degrees / mm of head motion, spread over the whole sequence
  // whatever its length.
  Gentle,
  // What a real capture holds, in real time at the sequence's fps: speech
  // (syllables at 3.5-5.5 Hz, the jaw 1-6 degrees), wide openings up to 27
  // degrees (lips 0-60 mm apart) that open in a quarter of a second, lips
  // pressed and rolled in, smiles, frowns, puckers, brows, blinks every few
  // seconds, and head turns of more than +-10 degrees in yaw, pitch and roll
  // and +-15 mm, some of them fast.
  Real,
};

// The performance of `frames` frames at `fps`. Frame 0 is the neutral rest pose.
std::vector<FrameState> make_performance(int frames, std::uint64_t seed,
                                         PerformanceKind kind = PerformanceKind::Gentle,
                                         double fps = 30.0);

// Per-vertex deformation basis of the rest head.
struct Rig {
  std::vector<float> jaw_weight;  // #V, fraction of the jaw's rotation each vertex follows
  float jaw_max_deg = 10.f;       // rotation at full opening
  Eigen::Vector2f jaw_axis_yz{0, 0};
  // #V x 3 displacements at full activation, mm.
  MatX3f smile, frown, pucker, brow_raise, blink_right, blink_left, lip_press;
};

Rig make_rig(const Head& head);

// Deformed vertex positions (#V x 3, mm) for one frame's state.
MatX3f deform(const Head& head, const Rig& rig, const FrameState& state);

}  // namespace hf::synth
