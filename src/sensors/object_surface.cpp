/// @file
/// @brief Dense object surface samples with a KD-tree.
#include "gears/sensors/object_surface.hpp"

#include "gears/geometry/sample_surface.hpp"

namespace gears {

ObjectSurface::ObjectSurface(const TriangleMesh& mesh, int num_samples, uint64_t seed)
    : ObjectSurface(sample_surface(mesh, num_samples, seed)) {}

ObjectSurface::ObjectSurface(SurfaceSamples&& samples)
    : m_normals(std::move(samples.normals)), m_index(samples.points) {}

}  // namespace gears
