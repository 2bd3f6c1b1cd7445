#include "imhap/io/sequence_json.h"

#include <filesystem>

#include "imhap/core/format.h"
#include "json_util.h"

namespace imhap {

using detail::FieldError;
using detail::Json;
using detail::Member;

Expected<SequenceFile> SequenceFromJson(std::string_view text, const std::string& source, const std::string& folder) {
  auto parsed = detail::ParseJson(text, source);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  if (!j.is_object()) return FieldError(source, "(top level)", "expected an object with a \"sequence\" array");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "body" && it.key() != "fps" && it.key() != "sequence" && it.key() != "description" &&
        it.key() != "insert_transitions") {
      return FieldError(source, it.key(), "unknown key (keys: body, fps, sequence, insert_transitions, description)");
    }
  }
  SequenceFile file;
  if (const Json* body = Member(j, "body")) {
    Status status = detail::ParseBodyField(*body, source, folder, &file.body, &file.inline_body);
    if (!status) return status.error();
  }
  if (const Json* fps = Member(j, "fps")) {
    auto v = detail::GetNumber(*fps, source, "fps");
    if (!v) return v.error();
    file.fps = *v;
  }
  if (const Json* insert = Member(j, "insert_transitions")) {
    if (!insert->is_boolean()) return FieldError(source, "insert_transitions", "expected true or false");
    file.options.insert_transitions = insert->get<bool>();
  }
  const Json* sequence = Member(j, "sequence");
  if (!sequence || !sequence->is_array() || sequence->empty()) {
    return FieldError(source, "sequence", "expected a non-empty array of motions");
  }
  for (std::size_t i = 0; i < sequence->size(); ++i) {
    const Json& item = (*sequence)[i];
    const std::string path = "sequence[" + std::to_string(i) + "]";
    SequenceStep step;
    step.where = source + ": " + path;
    const Json* motion = Member(item, "motion");
    if (!motion || !motion->is_string()) return FieldError(source, path + ".motion", "missing, or not a motion name");
    step.motion = motion->get<std::string>();
    for (auto it = item.begin(); it != item.end(); ++it) {
      if (it.key() == "motion") continue;
      std::string value;
      if (it->is_number()) {
        value = FormatExact(it->get<double>());
      } else if (it->is_string()) {
        value = it->get<std::string>();
      } else if (it->is_boolean()) {
        value = it->get<bool>() ? "true" : "false";
      } else {
        return FieldError(source, path + "." + it.key(), "expected a number, a name or true/false");
      }
      step.settings.push_back({it.key(), value});
    }
    file.steps.push_back(step);
  }
  return file;
}

Expected<SequenceFile> LoadSequenceFile(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  const std::filesystem::path p(path);
  return SequenceFromJson(*text, path, p.has_parent_path() ? p.parent_path().string() : ".");
}

}  // namespace imhap
