#pragma once
// Textures with the head's rigid motion taken out (issue 14). Frame 0's scan,
// laid out on the sequence's cylinder, gives every texel q a point S(q) of
// the face; in frame f that point has moved rigidly to pose_f^-1 S(q), and
// the head-fixed frame f shows frame f's texture there. So a head turning
// 12 degrees, tilting or coming 15 mm closer no longer shifts, rotates and
// scales every patch of the texture: only the face's own motion is left
// (the jaw, the lips, the brows), and the trackers follow that. A position
// found in head-fixed frame f maps back to frame f's texture through the
// same map. The geometry used is frame 0's alone (holes filled), so the map
// is smooth and the same in every frame up to the pose: the frames' own
// scans, with their noise and their holes in new places every frame, never
// enter it.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/track/head_pose.h"
#include "model/track/ncc.h"

namespace hf::track {

class HeadFixedFrames {
 public:
  // Frame 0: its texture (CV_8UC3 BGR or grey) and scan, and the sequence's
  // cylinder; frame 0 is used as it is.
  HeadFixedFrames(const cv::Mat& texture0, const Mesh& mesh0, const Cylinder& cylinder,
                  int max_levels);

  // Adds the next frame: its texture and its head pose (head_pose.h).
  // Throws hf::Error when the texture's size is not frame 0's.
  void add_frame(const cv::Mat& texture, const HeadPose& pose);

  const Sequence& sequence() const { return seq_; }
  int num_frames() const { return seq_.num_frames(); }
  const std::vector<HeadPose>& poses() const { return poses_; }

  // The pixel of frame `frame`'s own texture that head-fixed pixel q shows
  // (both in the trackers' convention: pixel centres at integers). q itself
  // in frame 0, and where frame 0's scan has no surface near q.
  Eigen::Vector2f to_texture(int frame, const Eigen::Vector2f& q) const;
  // The linear part of to_texture near q (central differences, 0.5 px): how
  // frame 0's texture is stretched and turned there in frame `frame`'s.
  Eigen::Matrix2f jacobian(int frame, const Eigen::Vector2f& q) const;
  // Its inverse: the head-fixed pixel that shows pixel p of frame `frame`'s
  // texture (Newton's method on to_texture from the rigid motion's guess, to
  // 0.01 px; the nearest it gets where the map tears, at an eye's or the
  // capture's edge).
  Eigen::Vector2f to_head_fixed(int frame, const Eigen::Vector2f& p) const;

 private:
  bool surface_at(const Eigen::Vector2f& q, Eigen::Vector3f* p) const;
  Cylinder cylinder_;
  cv::Mat surface_;  // CV_32FC3: frame 0's surface point (mm) at each texel; x = NaN where none
  Sequence seq_;
  std::vector<HeadPose> poses_;
};

}  // namespace hf::track
