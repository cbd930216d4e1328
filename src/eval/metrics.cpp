/// @file
/// @brief MPJPE, jitter and contact IoU.
#include "gears/eval/metrics.hpp"

#include <cmath>
#include <limits>

#include "gears/core/error.hpp"
#include "gears/geometry/point_index.hpp"

namespace gears {

std::vector<uint8_t> contact_map(const ObjectSurface& surface, const Points& hand_verts_object,
                                 float threshold) {
  std::vector<uint8_t> contact(surface.size(), 0);
  if (hand_verts_object.rows() == 0) return contact;
  // Index the hand vertices; a ball query of the threshold per object sample (a nearest-point
  // search would visit most of the tree for the many samples far from the hand).
  const PointIndex hand(hand_verts_object);
  const NeighbourTable near = hand.radius_query_batch(surface.points(), threshold, 1);
  for (int i = 0; i < surface.size(); ++i) contact[i] = near.counts[i] > 0 ? 1 : 0;
  return contact;
}

void ContactIoU::add_frame(const std::vector<uint8_t>& predicted,
                           const std::vector<uint8_t>& truth) {
  GEARS_CHECK(predicted.size() == truth.size(), "contact maps differ in size: ", predicted.size(),
              " vs ", truth.size());
  size_t inter = 0, uni = 0, gt = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    inter += predicted[i] && truth[i];
    uni += predicted[i] || truth[i];
    gt += truth[i];
  }
  if (gt == 0) return;  // no ground-truth contact: the frame does not count
  m_sum += static_cast<double>(inter) / static_cast<double>(uni);
  ++m_frames;
}

double ContactIoU::mean() const {
  return m_frames ? m_sum / m_frames : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace gears
