// Dynamic balance: the zero-moment point (ZMP) of a clip, frame by frame, from every segment's
// mass, CoM acceleration and rate of change of angular momentum (Newton-Euler over the rigid
// segments, not the cart-table approximation). docs/quality-check.md, "Dynamic balance".
//
// Method, for the frames of one continuous range (see ZmpRanges):
// - each segment's world CoM c_i (SegmentCom) is differentiated twice by central differences
//   over the frame times: a_i = 2 ((c⁺ − c)/h⁺ − (c − c⁻)/h⁻) / (h⁺ + h⁻);
// - each segment's spin angular momentum is taken at the half steps between frames:
//   ω = log(R⁺ R⁻¹) / h from the consecutive world rotations, L = R I Rᵀ ω with R the rotation
//   half-way between them and I = SegmentInertia (body.h); dL/dt = (L⁺½ − L⁻½) / ((h⁺ + h⁻)/2);
// - the ground must supply F = Σ mᵢ (aᵢ − g) and, about the world origin,
//   M = Σ [cᵢ × mᵢ (aᵢ − g) + dLᵢ/dt], with g = (0, −kGravity, 0);
// - the ZMP is the floor point (y = 0) about which the horizontal components of M − p × F vanish:
//   p = (M_z / F_y, 0, −M_x / F_y).
// A static pose gives the CoM's ground projection; a point mass at height h accelerating
// horizontally by a gives the projection offset by −(h/g) a.
//
// End frames: the first and last frame of a range take the accelerations and dL/dt of their
// neighbour (exact for constant acceleration); a range of two frames has no acceleration, a
// range of one frame is static.
#pragma once

#include <utility>
#include <vector>

#include "imhap/core/clip.h"

namespace imhap {

inline constexpr double kGravity = 9.81;  // m/s², along −Y

// The frame ranges [first, last] (inclusive) that ComputeZmp differentiates separately: one per
// motion of the clip (a sequence's motions meet with a velocity discontinuity, so no derivative
// crosses a join), in order of first frame, plus one for each run of frames no motion covers. A
// clip without motion records is one range. Consecutive motions share their join frame.
std::vector<std::pair<int, int>> ZmpRanges(const Clip& clip);

// The ZMP of every frame of `clip` (m, world, y = 0), indexed by frame. A frame shared by two
// motions gets the value of the motion that starts there. Where the vertical ground force
// F_y = Σ mᵢ (aᵢ,y + g) is not positive (free fall) the ZMP does not exist and x, z are NaN.
std::vector<Vec3> ComputeZmp(const Clip& clip);

// The ZMP of frames [first, last] of `clip` as one continuous range (values indexed from
// `first`). Empty when the range is empty or outside the clip.
std::vector<Vec3> ComputeZmpRange(const Clip& clip, int first, int last);

// The same ZMP computed independently, for cross-checks: the whole-body form
// M = M_tot c × (a_c − g) + dH_c/dt, with c the whole-body CoM (from the segment masses),
// a_c its central second difference and H_c the angular momentum about the CoM at the half
// steps (Σ mᵢ rᵢ × Δrᵢ / h plus the spins, with rᵢ = cᵢ − c, rotations as matrices). Equal to
// ComputeZmpRange up to rounding.
std::vector<Vec3> ComputeZmpTotalMomentRange(const Clip& clip, int first, int last);

// Signed distance (m) of each ZMP point from the support polygon of its frame's planted contacts
// (SupportDistance, quality.h; negative inside). +infinity where nothing is planted, NaN where
// the ZMP is undefined. `zmp` is indexed from frame `first`.
std::vector<double> ZmpSupportDistance(const Clip& clip, const std::vector<Vec3>& zmp, int first = 0);

}  // namespace imhap
