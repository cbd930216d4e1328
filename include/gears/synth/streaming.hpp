/// @file
/// @brief Streaming synthesis for live use (VR, teleoperation): frames go in one at a time,
/// hand poses come out with a bounded look-ahead, equal to offline synthesize() up to the
/// window blending and the hand fitting (fitted per chunk here, per sequence there).
#pragma once

#include <memory>

#include "gears/core/sequence.hpp"
#include "gears/core/transform.hpp"
#include "gears/synth/synthesize.hpp"

namespace gears {

/// Frames go in with push(), finished frames come out of push() and finish().
///
/// Window k covers frames [k·S, k·S + W) (W the window, S = W − overlap, as offline) and runs
/// as soon as its trajectory features are exact: they look `trajectory_reach()` frames ahead,
/// so window k runs when frame k·S + W − 1 + trajectory_reach() has arrived (+ lookahead() with
/// a shorter one). A frame is final once every window covering it ran and it is W frames old
/// (the stream's last window may still cover it), so the latency is at most latency_frames().
/// finish() runs the last window ending at the final frame, as offline synthesis does, so the
/// joints of the whole stream equal synthesize()'s with fitting off (tested to 1e-5).
/// With fitting on, each chunk of final frames is fitted on its own, the shape (β) of the
/// first chunk kept for the rest.
class StreamingSynthesizer {
 public:
  /// mesh: the object in its template frame; side "right" or "left"; fps of the stream.
  /// `lookahead`: the future frames a window waits for, from 0 to trajectory_reach() (−1, the
  /// default: all, which makes the stream equal offline synthesis). With fewer, a window runs
  /// sooner and its trajectory features hold the newest pose for the frames still to come, as
  /// they do at a clip's end: lower latency for some accuracy (README, "live use").
  /// The model and hand must outlive the synthesizer.
  StreamingSynthesizer(const TriangleMesh& mesh, Checkpoint& model, const HandModel& hand,
                       const std::string& side, double fps, SynthesisOptions options = {},
                       int lookahead = -1);
  ~StreamingSynthesizer();
  StreamingSynthesizer(const StreamingSynthesizer&) = delete;
  StreamingSynthesizer& operator=(const StreamingSynthesizer&) = delete;

  /// Adds the next frame's wrist and object poses (world). Returns the frames that became
  /// final (possibly none) as a Sequence of those frames: wrist/object keys, joints,
  /// joints_init and, when fitting, the hand parameters (and vertices when asked).
  Sequence push(const RigidTransform& wrist, const RigidTransform& object);

  /// Ends the stream: returns every frame not yet returned. Further pushes throw.
  Sequence finish();

  int frames_in() const;   ///< frames pushed so far
  int frames_out() const;  ///< frames returned so far
  /// Frames the trajectory features look ahead (half the samples times the step).
  int trajectory_reach() const;
  /// Future frames a window waits for: trajectory_reach(), or the constructor's lookahead.
  int lookahead() const;
  /// Largest number of frames between a frame's push and its return, finish() aside.
  int latency_frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace gears
