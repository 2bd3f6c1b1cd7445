// libFuzzer target: BodyFromJson and, for bodies it accepts, BuildSkeleton.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "imhap/io/body_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto body = imhap::BodyFromJson(text, "fuzz.json");
  if (body) (void)imhap::BuildSkeleton(*body);
  return 0;
}
