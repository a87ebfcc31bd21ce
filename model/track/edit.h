#pragma once
// Correction by hand: a person sets landmark L in frame F, which locks it
// there; the frames between L's neighbouring anchors (frame 0, where it was
// seeded or placed, and every lock) are re-tracked in both directions and the
// two passes blended linearly, so the track passes exactly through every
// anchor. Undoable through TrackEditor. The GUI's editor is built on this.
#include <Eigen/Core>
#include <vector>

#include "model/track/hand.h"
#include "model/track/ncc.h"
#include "model/track/tracks.h"

namespace hf::track {

struct EditOptions {
  HandOptions hand;  // for hand landmarks; auto landmarks use tracks.params
};

// Sets tracks.tracks[index].px[frame] = pos (texture pixels), adds `frame` to
// its locks and re-tracks from the previous anchor to the next one (or to the
// last frame when there is none). `seq` must be the sequence the tracks were
// made on (same frame count and size). Throws hf::Error when index, frame or
// the frame count do not fit.
void set_landmark(Tracks& tracks, int index, int frame, const Eigen::Vector2f& pos,
                  const Sequence& seq, const EditOptions& options = {});

// Removes the lock of landmark `index` at `frame` (a no-op if it has none) and
// re-tracks the frames between the anchors around it.
void unlock_landmark(Tracks& tracks, int index, int frame, const Sequence& seq,
                     const EditOptions& options = {});

// Edits with an undo/redo history of whole Tracks states (a few hundred KB each).
class TrackEditor {
 public:
  TrackEditor(Tracks tracks, const Sequence& seq, EditOptions options = {})
      : tracks_(std::move(tracks)), seq_(&seq), options_(std::move(options)) {}

  const Tracks& tracks() const { return tracks_; }
  void set_landmark(int index, int frame, const Eigen::Vector2f& pos);
  void unlock(int index, int frame);
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  // Return false when there is nothing to undo / redo.
  bool undo();
  bool redo();

 private:
  Tracks tracks_;
  const Sequence* seq_;
  EditOptions options_;
  std::vector<Tracks> undo_, redo_;
};

}  // namespace hf::track
