#include "imhap/core/skeleton.h"

namespace imhap {

std::optional<Joint> FindJoint(std::string_view name) {
  for (int j = 0; j < kJointCount; ++j) {
    if (kJointNames[j] == name || kJointNames11[j] == name) return static_cast<Joint>(j);
  }
  return std::nullopt;
}

std::optional<Joint> FindSegment(std::string_view name) {
  for (int j = 0; j < kJointCount; ++j) {
    if (kSegmentNames[j] == name) return static_cast<Joint>(j);
  }
  return std::nullopt;
}

std::optional<Site> FindSite(std::string_view name) {
  for (int s = 0; s < kSiteCount; ++s) {
    if (kSiteNames[s] == name) return static_cast<Site>(s);
  }
  return std::nullopt;
}

}  // namespace imhap
