// Body descriptions: the editable form of a skeleton, filled from anthropometric presets
// (docs/body.md, ../shared/reference/BIOMECH.md §2) and overridable per segment.
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "imhap/core/expected.h"
#include "imhap/core/skeleton.h"

namespace imhap {

// One segment of a body description.
struct SegmentSpec {
  double length = 0.0;                   // m, see docs/body.md for what each segment's length spans
  double mass = 0.0;                     // kg
  Vec3 com_per_length = Vec3::Zero();    // segment CoM in its joint frame, divided by length
};

// The editable body: segment lengths and masses plus the few proportions that are not a
// segment's length. BuildSkeleton validates it and turns it into a Skeleton.
struct BodyDescription {
  std::string name;
  std::string description;                         // free text from a body file
  std::string mass_table;                          // which segment-mass table the preset used
  std::array<SegmentSpec, kJointCount> segments{}; // indexed by Joint (the segment it drives)
  double sacroiliac_fraction = 0.0;   // sacroiliac height above the root / sacrum length
  double shoulder_fraction = 0.0;     // shoulder height above vl5 / l5 length
  double shoulder_half_width = 0.0;   // m, lateral distance of each shoulder from the midline
  Vec3 hindfoot_direction = Vec3::Zero();  // unit vector ankle -> metatarsophalangeal joint
  Vec3 heel_per_length = Vec3::Zero();     // heel site in the ankle frame / hindfoot length
  double ischial_height = 0.0;        // m, hip joint centre above the sitting bones
  double foot_breadth = 0.0;          // m
};

// A named anthropometric preset.
struct BodyPreset {
  std::string_view name;
  double stature;          // m
  double mass;             // kg
  std::string_view mass_table;
  std::string_view description;
};

// The built-in presets: adult-male (default), adult-female, tall-adult, short-adult, child.
std::span<const BodyPreset> BodyPresets();

// Valid ranges for whole-body values.
inline constexpr double kMinStature = 0.5, kMaxStature = 2.6;  // m
inline constexpr double kMinMass = 5.0, kMaxMass = 400.0;      // kg

// Builds the description of a preset, optionally at another stature (m) and mass (kg): lengths
// scale with stature, masses with mass. Fails on an unknown preset or an out-of-range value.
Expected<BodyDescription> MakePresetBody(std::string_view preset,
                                         std::optional<double> stature = std::nullopt,
                                         std::optional<double> mass = std::nullopt);

// Rescales a description to another stature (m) and/or total mass (kg): every length by the
// stature ratio, every mass by the mass ratio. Fails on out-of-range values.
Status ScaleBody(BodyDescription* body, std::optional<double> stature, std::optional<double> mass);

// Sets one value by key "<segment>.length" or "<segment>.mass" (m, kg). A segment name without
// its side prefix ("thigh") sets both sides. Fails naming the key or the value.
Status SetBodyValue(BodyDescription* body, std::string_view key, double value);

// Validates a description (positive finite lengths, non-negative finite masses, a positive total
// mass, a stature in range) and builds the runtime skeleton; the error names the bad segment.
Expected<Skeleton> BuildSkeleton(const BodyDescription& body);

// --- segment inertia (docs/body.md, "Segment inertia") ---------------------------------------
// Each segment is a rigid body with principal axes: `axis` along the segment (unit, in the
// segment's joint frame, which at rest is parallel to the world) and any two axes across it.
// `transverse` and `axial` are the radii of gyration (m) about the segment's CoM across and
// along the segment. The transverse radius is Dempster's Rg/L via Winter 2009 Table 4.1
// (BIOMECH.md §2a) times the segment length; the axial radius is that of the uniform solid
// cylinder with the same length and transverse radius. The torso segments, for which the table
// gives no radius, are solid cylinders over the span of their mass, half the hip width in radius.
struct SegmentGyration {
  Vec3 axis = Vec3::UnitY();
  double transverse = 0.0;  // m
  double axial = 0.0;       // m
};

// The principal-axes model of segment `joint` (the segment it drives) of `skeleton`. It needs
// only the skeleton's lengths, offsets, sites and stature, so it works for every skeleton (a
// preset, a body file, a loaded character or a clip file's skeleton).
SegmentGyration SegmentGyrationOf(const Skeleton& skeleton, int joint);

// Inertia tensor (kg m²) of segment `joint` about its CoM, in its joint frame:
// m (k_t² (1 − a aᵀ) + k_a² a aᵀ). In the world: R I Rᵀ with R the joint's world orientation.
Eigen::Matrix3d SegmentInertia(const Skeleton& skeleton, int joint);

}  // namespace imhap
