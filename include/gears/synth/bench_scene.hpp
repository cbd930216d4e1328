/// @file
/// @brief The speed benchmarks' scene (`gears bench`, bench/synth_bench): a procedural 10 cm
/// mug that the right hand comes down onto over the first half of the clip, then lifts and
/// turns with it over the second half.
#pragma once

#include "gears/core/sequence.hpp"
#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// The benchmark mug (ObjectKind::kMug, 10 cm, object seed 1), template frame.
const TriangleMesh& bench_mug();

/// `frames` frames (at least 2) at 30 fps with obj_mesh "mug": the palm (−y) comes 20 cm down
/// onto the mug over the first half, then hand and mug rise 15 cm together and turn 0.8 rad
/// about z over the second half. The wrist's pose relative to the mug is fixed from mid-clip on.
Sequence mug_reach_and_carry(int frames = 120);

}  // namespace gears
