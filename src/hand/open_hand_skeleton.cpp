/// @file
/// @brief The open hand's anthropometric skeleton and implicit surface (right hand, rest pose:
/// fingers along −x, thumb towards +z, palm facing −y; DESIGN §3).
#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"
#include "open_hand_internal.hpp"

namespace gears {

const std::array<const char*, kOpenHandBetas> kOpenHandBetaNames = {
    "size",          "palm_width",  "palm_length",  "thumb_length",     "index_length",
    "middle_length", "ring_length", "pinky_length", "finger_thickness", "palm_thickness"};

namespace open_hand_detail {

namespace {

constexpr float kRefLength = 0.185f;  // the hand length the offsets below are given for

// Standard deviations per unit β: rough adult population spreads. Hand length of adults is
// about 17–20 cm across sexes (mean ≈ 18.5 cm), one pooled σ ≈ 1.1 cm; proportions (palm
// breadth and length, finger lengths, thickness) vary by a few per cent independently of size.
constexpr float kSigmaLength = 0.011f;
constexpr float kSigmaPalmWidth = 0.055f;
constexpr float kSigmaPalmLength = 0.04f;
constexpr float kSigmaFingerLength = 0.045f;
constexpr float kSigmaThickness = 0.07f;
constexpr float kSigmaPalmThickness = 0.08f;

// Segment lengths as fractions of hand length (wrist crease to middle fingertip), from
// Buchholz, Armstrong & Goldstein 1992, "Anthropometric data for describing the kinematics of
// the human hand", Ergonomics 35(3):261–273, Table 2 (metacarpal, proximal, middle, distal;
// the thumb has no middle phalanx). Fingers here: index, middle, ring, pinky.
constexpr std::array<std::array<float, 4>, 4> kFingerSegments = {{
    {0.374f, 0.265f, 0.143f, 0.097f},  // index
    {0.373f, 0.277f, 0.170f, 0.108f},  // middle
    {0.336f, 0.259f, 0.165f, 0.107f},  // ring
    {0.295f, 0.206f, 0.117f, 0.093f},  // little
}};
constexpr std::array<float, 3> kThumbSegments = {0.251f, 0.196f, 0.158f};
// The carpus: the middle finger's segments sum to 0.928 of hand length; the rest lies
// between the wrist joint and the carpometacarpal joints.
constexpr float kCarpus = 1.0f - (0.373f + 0.277f + 0.170f + 0.108f);

// Knuckle (MCP) spread across the palm (z, metres at the reference length): ~1.9 cm between
// neighbouring metacarpal heads, 8.5 cm palm breadth at the knuckles.
constexpr std::array<float, 4> kKnuckleZ = {0.0280f, 0.0085f, -0.0110f, -0.0295f};
// Finger directions in the palm plane, degrees from −x towards +z (a slight natural fan).
constexpr std::array<float, 4> kFanDeg = {5.0f, 0.0f, -5.0f, -11.0f};
// Finger radii at MCP, PIP, DIP and tip (metres), chosen to match typical adult finger
// breadths averaged with finger depth: ~1.6–1.9 cm at the base, ~1.2–1.3 cm at the tip.
constexpr std::array<std::array<float, 4>, 4> kFingerRadii = {{
    {0.0090f, 0.0085f, 0.0074f, 0.0065f},  // index
    {0.0093f, 0.0088f, 0.0077f, 0.0066f},  // middle
    {0.0087f, 0.0082f, 0.0072f, 0.0063f},  // ring
    {0.0079f, 0.0073f, 0.0065f, 0.0058f},  // little
}};
// Thumb: CMC (thenar mass), MCP, IP, tip.
constexpr std::array<float, 4> kThumbRadii = {0.0125f, 0.0105f, 0.0095f, 0.0082f};
// Thumb carpometacarpal joint: at the palm's base on the radial (+z), palmar (−y) side.
const Vec3 kThumbCmc(-0.030f, -0.008f, 0.021f);
// Thumb bone directions (metacarpal, proximal, distal): forward (−x), out (+z) and a little
// palmar (−y), curling slightly towards the fingers distally.
const std::array<Vec3, 3> kThumbDirs = {Vec3(-0.62f, -0.25f, 0.74f), Vec3(-0.70f, -0.24f, 0.67f),
                                        Vec3(-0.76f, -0.22f, 0.61f)};

// gears joint of each finger's MCP (index, middle, ring, pinky) and the finger_length entry
// of each (Params::finger_length is thumb, index, middle, ring, pinky).
constexpr std::array<int, 4> kMcpJoint = {1, 4, 10, 7};
constexpr std::array<int, 4> kLengthEntry = {1, 2, 3, 4};

}  // namespace

Params params_for(const OpenHandOptions& options, const Eigen::VectorXf& betas) {
  GEARS_CHECK(betas.size() <= kOpenHandBetas, "open hand: ", betas.size(),
              " shape coefficients given, the open hand has ", kOpenHandBetas);
  auto b = [&](int k) { return k < betas.size() ? betas[k] : 0.0f; };
  Params p;
  p.length = options.hand_length + kSigmaLength * b(0);
  p.palm_width = 1.0f + kSigmaPalmWidth * b(1);
  p.palm_length = 1.0f + kSigmaPalmLength * b(2);
  for (int f = 0; f < kNumFingers; ++f) p.finger_length[f] = 1.0f + kSigmaFingerLength * b(3 + f);
  p.thickness = 1.0f + kSigmaThickness * b(8);
  p.palm_thickness = 1.0f + kSigmaPalmThickness * b(9);
  return p;
}

Skeleton make_skeleton(const Params& p) {
  GEARS_CHECK(p.length > 0.05f && p.length < 0.5f, "open hand: hand length ", p.length,
              " m is implausible; give metres (e.g. 0.185)");
  Skeleton s;
  const float H = p.length;
  const float u = H / kRefLength;  // uniform scale of the metre offsets above
  s.palm_scale = u * Vec3(p.palm_length, p.palm_thickness, p.palm_width);
  const float r_scale = u * p.thickness;
  s.joints[0] = Vec3::Zero();

  for (int f = 0; f < 4; ++f) {
    const std::array<float, 4>& seg = kFingerSegments[f];
    // The metacarpal runs from its CMC joint (at the carpus, halfway out in z) to the knuckle.
    const float z = kKnuckleZ[f];
    const float meta = seg[0] * kRefLength;
    const float x = kCarpus * kRefLength + std::sqrt(meta * meta - 0.25f * z * z);
    const Vec3 mcp = s.palm_scale.cwiseProduct(Vec3(-x, 0.0f, z));
    const float fan = kFanDeg[f] * static_cast<float>(M_PI) / 180.0f;
    const Vec3 dir(-std::cos(fan), 0.0f, std::sin(fan));
    const float L = H * p.finger_length[kLengthEntry[f]];
    const int j = kMcpJoint[f];
    s.joints[j] = mcp;
    s.joints[j + 1] = mcp + L * seg[1] * dir;
    s.joints[j + 2] = s.joints[j + 1] + L * seg[2] * dir;
    const Vec3 tip = s.joints[j + 2] + L * seg[3] * dir;  // the fingertip's surface
    const std::array<float, 4>& r = kFingerRadii[f];
    const std::array<Vec3, 4> ends = {s.joints[j], s.joints[j + 1], s.joints[j + 2],
                                      tip - r_scale * r[3] * dir};
    for (int k = 0; k < 3; ++k)
      s.bones[j + k] = {j + k, ends[k], ends[k + 1], r_scale * r[k], r_scale * r[k + 1]};
  }
  {
    const float L = H * p.finger_length[0];
    s.joints[13] = s.palm_scale.cwiseProduct(kThumbCmc);
    for (int k = 0; k < 2; ++k)
      s.joints[14 + k] = s.joints[13 + k] + L * kThumbSegments[k] * kThumbDirs[k].normalized();
    const Vec3 d3 = kThumbDirs[2].normalized();
    const Vec3 tip = s.joints[15] + L * kThumbSegments[2] * d3;
    const std::array<Vec3, 4> ends = {s.joints[13], s.joints[14], s.joints[15],
                                      tip - r_scale * kThumbRadii[3] * d3};
    for (int k = 0; k < 3; ++k)
      s.bones[13 + k] = {13 + k, ends[k], ends[k + 1], r_scale * kThumbRadii[k],
                         r_scale * kThumbRadii[k + 1]};
  }

  // Palm: from just proximal of the wrist joint to just distal of the knuckle line (the line
  // through the index and pinky knuckles), 6.2 cm wide at the wrist, 8.5 cm at the knuckles,
  // 2.7 cm thick, its mid-plane slightly palmar of the joints (the palmar pads).
  Palm& palm = s.palm;
  const Vec3 ki = s.joints[1], kp = s.joints[7];
  palm.line_dxdz = (ki.x() - kp.x()) / (ki.z() - kp.z());
  palm.line_x0 = kp.x() - palm.line_dxdz * kp.z() - 0.006f * s.palm_scale.x();
  palm.x_prox = 0.012f * s.palm_scale.x();
  palm.half_width_prox = 0.031f * s.palm_scale.z();
  palm.half_width_dist = 0.0425f * s.palm_scale.z();
  palm.z_centre = -0.001f * s.palm_scale.z();
  palm.y_centre = -0.002f * s.palm_scale.y();
  palm.half_thickness = 0.0135f * s.palm_scale.y();
  return s;
}

namespace {

float capsule_distance(const OpenHandBone& c, const Vec3& p) {
  const Vec3 ab = c.b - c.a;
  const float t = std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
  return (p - (c.a + t * ab)).norm() - (c.ra + t * (c.rb - c.ra));
}

float palm_distance(const Palm& m, const Vec3& p) {
  // Rounded box whose rounding radius is the half thickness (a stadium cross-section), with
  // its distal face sheared along the knuckle line and its width tapered along x.
  const float rr = m.half_thickness;
  const float x_dist = m.line_x0 + m.line_dxdz * p.z();
  const float cx = 0.5f * (m.x_prox + x_dist), hx = 0.5f * (m.x_prox - x_dist);
  const float a = std::clamp(p.x() / x_dist, 0.0f, 1.0f);  // 0 at the wrist, 1 at the knuckles
  const float hz = m.half_width_prox + a * (m.half_width_dist - m.half_width_prox);
  const Vec3 q(std::abs(p.x() - cx) - (hx - rr),
               std::abs(p.y() - m.y_centre) - (m.half_thickness - rr),
               std::abs(p.z() - m.z_centre) - (hz - rr));
  return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f) - rr;
}

// Polynomial smooth minimum with blend radius k.
float smooth_min(float a, float b, float k) {
  const float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - 0.25f * h * h * k;
}

}  // namespace

std::array<float, kNumSkinJoints> part_distances(const Skeleton& s, const Vec3& p) {
  std::array<float, kNumSkinJoints> d{};
  d[0] = palm_distance(s.palm, p);
  for (int j = 1; j < kNumSkinJoints; ++j) d[j] = capsule_distance(s.bones[j], p);
  return d;
}

float hand_field(const Skeleton& s, const Vec3& p) {
  const std::array<float, kNumSkinJoints> d = part_distances(s, p);
  // Fingers join each other only where their capsules overlap (a hard union keeps gaps
  // between neighbouring fingers open); the palm blends smoothly into all of them (webs,
  // knuckles, the thenar eminence).
  const float fingers = *std::min_element(d.begin() + 1, d.end());
  return smooth_min(d[0], fingers, 0.010f * s.palm_scale.x());
}

Mat3 joint_axes(const Skeleton& s, int j) {
  GEARS_CHECK(j >= 1 && j < kNumSkinJoints, "open hand: joint ", j, " has no axes (give 1–15)");
  Mat3 axes;
  if (j < 13) {
    axes.col(0) = Vec3::UnitZ();  // −x turns towards −y (the palm): positive about +z
    axes.col(1) = Vec3::UnitY();  // −x turns towards +z (the thumb): positive about +y
    axes.col(2) = Vec3::UnitX();
    return axes;
  }
  // Thumb: flexion carries the bone towards the palm and the little finger (−z, −y, a little
  // proximally); rotating about t × n by a positive angle turns t towards n.
  const Vec3 t = (s.bones[j].b - s.bones[j].a).normalized();
  Vec3 n = Vec3(0.3f, -0.5f, -0.8f);
  n = (n - n.dot(t) * t).normalized();
  axes.col(0) = t.cross(n);
  axes.col(1) = n;
  axes.col(2) = t;
  return axes;
}

bool chain_neighbours(int a, int b) {
  return a == b || kJointParents[a] == b || kJointParents[b] == a;
}

}  // namespace open_hand_detail
}  // namespace gears
