// libFuzzer target: SequenceFromJson and, for files it accepts (up to six motions), the
// sequence itself on the default body, so that random parameters reach the generators.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "imhap/io/sequence_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto file = imhap::SequenceFromJson(text, "fuzz.json", ".");
  if (!file || file->steps.size() > 6) return 0;
  static const imhap::Skeleton skeleton = *imhap::BuildSkeleton(*imhap::MakePresetBody("adult-male"));
  (void)imhap::GenerateSequence(skeleton, file->steps, imhap::GenerateOptions{30.0}, file->options);
  return 0;
}
