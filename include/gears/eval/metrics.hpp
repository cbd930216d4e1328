/// @file
/// @brief Per-sequence evaluation metrics of paper §4.2 (DESIGN §6): MPJPE, contact IoU and
/// jitter (core/joint_metrics.hpp). Penetration depth and intersection volume come from
/// data/grasp_quality.
#pragma once

#include <vector>

#include "gears/core/joint_metrics.hpp"
#include "gears/core/types.hpp"
#include "gears/sensors/object_surface.hpp"

namespace gears {

/// Binary contact map on an object's surface samples for one frame: sample i is in contact
/// when a hand vertex lies within `threshold` of it (paper: 2 mm). hand_verts are in the
/// object's template frame (move them with the inverse object pose first).
std::vector<uint8_t> contact_map(const ObjectSurface& surface, const Points& hand_verts_object,
                                 float threshold = 0.002f);

/// Accumulates contact IoU over frames: IoU of predicted against ground-truth contact maps,
/// averaged over the frames where the ground truth has contact (paper §4.2, C-IoU).
class ContactIoU {
 public:
  void add_frame(const std::vector<uint8_t>& predicted, const std::vector<uint8_t>& truth);
  /// Mean IoU in [0, 1] over frames with ground-truth contact; NaN when there were none.
  double mean() const;
  int frames_with_contact() const { return m_frames; }

 private:
  double m_sum = 0;
  int m_frames = 0;
};

}  // namespace gears
