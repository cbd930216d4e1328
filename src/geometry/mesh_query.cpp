/// @file
/// @brief MeshQuery over Embree 3: point queries for closest points, all-hit rays for parity.
#include "gears/geometry/mesh_query.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "gears/core/error.hpp"
#include "gears/geometry/closest_point_triangle.hpp"
#include "parallel.hpp"

namespace gears {
namespace {

/// One Embree device for the process: creating one starts Embree's thread pool, which costs
/// milliseconds, far more than a small scene's BVH. Never released (process lifetime).
RTCDevice shared_device() {
  static const RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    GEARS_CHECK(d != nullptr, "Embree: could not create a device (error ",
                static_cast<int>(rtcGetDeviceError(nullptr)), ")");
    return d;
  }();
  return device;
}

/// The ray directions of the inside vote: a Fibonacci spiral over the sphere, fixed so that the
/// answer is reproducible, and (by the spiral's irrational angle) never axis-aligned, so rays
/// from grid-aligned points do not run along the faces of axis-aligned meshes.
std::vector<Vec3> inside_directions() {
  std::vector<Vec3> dirs;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < MeshQuery::kInsideRays; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / MeshQuery::kInsideRays;
    const double r = std::sqrt(1.0 - z * z), phi = golden * i + 0.1;
    dirs.emplace_back(static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)),
                      static_cast<float>(z));
  }
  return dirs;
}

/// The intersect context extended with where the filter puts the hits; Embree passes the
/// context pointer through to the filter unchanged.
struct HitCollector {
  RTCIntersectContext context;
  std::vector<std::pair<float, unsigned>>* hits;
};

/// Records every candidate hit and rejects it, so traversal goes on to the end of the ray.
void collect_hits(const RTCFilterFunctionNArguments* args) {
  const auto* collector = reinterpret_cast<const HitCollector*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    collector->hits->emplace_back(RTCRayN_tfar(args->ray, args->N, i),
                                  RTCHitN_primID(args->hit, args->N, i));
    args->valid[i] = 0;
  }
}

}  // namespace

struct MeshQuery::Impl {
  TriangleMesh mesh;
  Points normals;
  RTCScene scene = nullptr;
  float eps_scale = 1;  // length scale of the mesh, for the hit-merging tolerance
  std::vector<Vec3> directions = inside_directions();

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

namespace {

struct ClosestSearch {
  const TriangleMesh* mesh;
  Vec3d p;
  double best_d2 = std::numeric_limits<double>::infinity();
  ClosestPoint best = {};

  Vec3d vertex(unsigned f, int k) const {
    return mesh->vertices.row(mesh->faces(f, k)).transpose().cast<double>();
  }
};

bool closest_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<ClosestSearch*>(args->userPtr);
  const unsigned f = args->primID;
  const TrianglePoint tp =
      closest_point_on_triangle(s->p, s->vertex(f, 0), s->vertex(f, 1), s->vertex(f, 2));
  const double d2 = (tp.point - s->p).squaredNorm();
  // Ties go to the smaller face index, so the answer does not depend on traversal order.
  if (d2 < s->best_d2 || (d2 == s->best_d2 && static_cast<int>(f) < s->best.face)) {
    s->best_d2 = d2;
    s->best.point = tp.point.cast<float>();
    s->best.face = static_cast<int>(f);
    s->best.barycentric = tp.barycentric.cast<float>();
    // Shrink the search ball, rounded up so a face at the same distance is not culled.
    const float r =
        std::nextafter(static_cast<float>(std::sqrt(d2)), std::numeric_limits<float>::infinity());
    if (r < args->query->radius) {
      args->query->radius = r;
      return true;
    }
  }
  return false;
}

}  // namespace

MeshQuery::MeshQuery(const TriangleMesh& mesh) : m_impl(std::make_unique<Impl>()) {
  mesh.validate();
  m_impl->mesh = mesh;
  m_impl->normals = mesh.face_normals();
  if (mesh.num_vertices() > 0) {
    m_impl->eps_scale = std::max(1e-3f, mesh.bounding_box().diagonal().norm());
  }
  RTCDevice device = shared_device();
  m_impl->scene = rtcNewScene(device);
  // ROBUST: watertight triangle tests, so a ray through a shared edge is not lost between the
  // two faces (that would flip a parity); duplicates are merged in ray_hits instead.
  rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_MEDIUM);
  if (mesh.num_faces() > 0) {
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), static_cast<size_t>(mesh.num_vertices())));
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), static_cast<size_t>(mesh.num_faces())));
    GEARS_CHECK(vb && ib, "Embree: could not allocate buffers for a mesh of ", mesh.num_vertices(),
                " vertices and ", mesh.num_faces(), " faces");
    std::copy(mesh.vertices.data(), mesh.vertices.data() + mesh.vertices.size(), vb);
    for (Eigen::Index i = 0; i < mesh.faces.size(); ++i) {
      ib[i] = static_cast<unsigned>(mesh.faces.data()[i]);
    }
    rtcSetGeometryIntersectFilterFunction(geom, collect_hits);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(m_impl->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(m_impl->scene);
  const RTCError err = rtcGetDeviceError(device);
  GEARS_CHECK(err == RTC_ERROR_NONE, "Embree: building the BVH of a mesh with ", mesh.num_faces(),
              " faces failed (error ", static_cast<int>(err), ")");
}

MeshQuery::~MeshQuery() = default;
MeshQuery::MeshQuery(MeshQuery&&) noexcept = default;
MeshQuery& MeshQuery::operator=(MeshQuery&&) noexcept = default;

const TriangleMesh& MeshQuery::mesh() const {
  return m_impl->mesh;
}

ClosestPoint MeshQuery::closest_point(const Vec3& p, float bound) const {
  ClosestSearch s{&m_impl->mesh, p.cast<double>()};
  if (m_impl->mesh.num_faces() == 0) return s.best;
  RTC_ALIGN(16) RTCPointQuery query;
  query.x = p.x();
  query.y = p.y();
  query.z = p.z();
  // A bound is widened by a relative 1e-5, so rounding in the caller's sum cannot cull the face.
  query.radius = std::isfinite(bound) ? std::max(bound, 0.0f) * (1 + 1e-5f) + 1e-9f
                                      : std::numeric_limits<float>::infinity();
  query.time = 0;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(m_impl->scene, &query, &context, closest_callback, &s);
  if (!std::isfinite(s.best_d2) && std::isfinite(bound))
    return closest_point(p);  // a bound below the distance: search the whole mesh
  s.best.distance = static_cast<float>(std::sqrt(s.best_d2));
  return s.best;
}

ClosestPoints MeshQuery::closest_point_batch(const Points& points) const {
  const Eigen::Index n = points.rows();
  ClosestPoints out{Points(n, 3), Eigen::VectorXi(n), Eigen::VectorXf(n), Points(n, 3)};
  detail::parallel_for(n, 256, [&](long b, long e) {
    for (long i = b; i < e; ++i) {
      const ClosestPoint c = closest_point(Vec3(points.row(i).transpose()));
      out.points.row(i) = c.point.transpose();
      out.faces[i] = c.face;
      out.distances[i] = c.distance;
      out.barycentric.row(i) = c.barycentric.transpose();
    }
  });
  return out;
}

float MeshQuery::unsigned_distance(const Vec3& p) const {
  return closest_point(p).distance;
}

Eigen::VectorXf MeshQuery::unsigned_distance_batch(const Points& points) const {
  return closest_point_batch(points).distances;
}

float MeshQuery::signed_distance(const Vec3& p) const {
  const float d = unsigned_distance(p);
  return is_inside(p) ? -d : d;
}

Eigen::VectorXf MeshQuery::signed_distance_batch(const Points& points) const {
  Eigen::VectorXf d(points.rows());
  detail::parallel_for(points.rows(), 128, [&](long b, long e) {
    for (long i = b; i < e; ++i) d[i] = signed_distance(Vec3(points.row(i).transpose()));
  });
  return d;
}

std::vector<RayHit> MeshQuery::ray_hits(const Vec3& origin, const Vec3& direction,
                                        float t_max) const {
  std::vector<RayHit> out;
  if (m_impl->mesh.num_faces() == 0) return out;
  std::vector<std::pair<float, unsigned>> raw;
  HitCollector collector;
  rtcInitIntersectContext(&collector.context);
  collector.hits = &raw;

  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = direction.x();
  rh.ray.dir_y = direction.y();
  rh.ray.dir_z = direction.z();
  rh.ray.tnear = 0;
  rh.ray.tfar = t_max;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_impl->scene, &collector.context, &rh);

  std::sort(raw.begin(), raw.end());
  raw.erase(std::unique(raw.begin(), raw.end(),
                        [](const auto& a, const auto& b) { return a.second == b.second; }),
            raw.end());
  // A face reported twice has the same t both times, so after the sort its copies are adjacent.
  // Then merge the different faces met at one crossing point (an edge or vertex).
  const float len = direction.norm();
  for (const auto& [t, f] : raw) {
    const bool front = m_impl->normals.row(f).dot(direction.transpose()) < 0;
    const float eps = 1e-6f * (m_impl->eps_scale + t * len) / std::max(len, 1e-30f);
    bool merged = false;
    for (auto it = out.rbegin(); it != out.rend() && t - it->t <= eps; ++it) {
      if (it->front_facing == front) {
        merged = true;
        break;
      }
    }
    if (!merged) out.push_back({t, static_cast<int>(f), front});
  }
  return out;
}

bool MeshQuery::is_inside(const Vec3& p) const {
  if (m_impl->mesh.num_faces() == 0) return false;
  int votes = 0;
  for (int i = 0; i < kInsideRays; ++i) {
    if (ray_hits(p, m_impl->directions[i]).size() % 2 == 1) ++votes;
    // Stop as soon as the majority is decided either way.
    if (2 * votes > kInsideRays) return true;
    if (2 * (votes + kInsideRays - 1 - i) < kInsideRays) return false;
  }
  return 2 * votes > kInsideRays;
}

Eigen::Matrix<bool, Eigen::Dynamic, 1> MeshQuery::is_inside_batch(const Points& points) const {
  Eigen::Matrix<bool, Eigen::Dynamic, 1> in(points.rows());
  detail::parallel_for(points.rows(), 128, [&](long b, long e) {
    for (long i = b; i < e; ++i) in[i] = is_inside(Vec3(points.row(i).transpose()));
  });
  return in;
}

}  // namespace gears
