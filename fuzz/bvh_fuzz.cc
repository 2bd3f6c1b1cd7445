// libFuzzer target: ParseBvh and, for files it accepts, forward kinematics of every frame.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "imhap/io/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto motion = imhap::ParseBvh(text, "fuzz.bvh");
  if (motion) {
    for (std::size_t f = 0; f < motion->frames.size() && f < 64; ++f) imhap::BvhWorldPositions(*motion, int(f));
  }
  return 0;
}
