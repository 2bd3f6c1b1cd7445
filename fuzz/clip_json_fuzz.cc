// libFuzzer target: ClipFromJson and, for clips it accepts, the quality check and re-writing.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "imhap/core/quality.h"
#include "imhap/io/clip_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto clip = imhap::ClipFromJson(text, "fuzz.json");
  if (clip) {
    imhap::CheckClip(*clip);
    (void)imhap::ClipToJson(*clip);
  }
  return 0;
}
