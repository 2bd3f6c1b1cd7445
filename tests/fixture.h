// Shared test helpers: bodies, seeded random numbers, tolerance helpers.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "imhap/core/body.h"
#include "imhap/core/kinematics.h"

namespace imhap::test {

inline Skeleton PresetSkeleton(std::string_view name) {
  auto body = MakePresetBody(name);
  EXPECT_TRUE(body.has_value()) << name;
  auto skeleton = BuildSkeleton(*body);
  EXPECT_TRUE(skeleton.has_value()) << name;
  return *skeleton;
}

inline std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const BodyPreset& p : BodyPresets()) names.emplace_back(p.name);
  return names;
}

// a fixed seed per test so that failures reproduce
inline std::mt19937_64 Rng(std::uint64_t seed) { return std::mt19937_64(seed); }

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

inline Quat RandomRotation(std::mt19937_64& rng) {
  Quat q(Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1), Uniform(rng, -1, 1));
  return q.normalized();
}

#define IMHAP_EXPECT_VEC_NEAR(a, b, tol) \
  EXPECT_LE(((a) - (b)).norm(), (tol)) << "  " #a " = " << (a).transpose() << "\n  " #b " = " << (b).transpose()

}  // namespace imhap::test
