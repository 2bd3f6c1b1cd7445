// Binary FBX reader. The layout (see src/io/fbx.cc, the writer):
//   file    = header, top-level records, a null record, footer
//   header  = "Kaydara FBX Binary  \0" 0x1a 0x00, uint32 version
//   record  = end offset (from the file's start), property count, property bytes (uint32 each
//             before 7500, uint64 from 7500), uint8 name length, name, properties,
//             [child records, null record]
//   null    = a record header of zeros (13 bytes, 25 from 7500), closing a child list
//   property= type code, value: 'C' bool byte, 'Y' int16, 'I' int32, 'L' int64, 'F' float32,
//             'D' float64, 'S' string and 'R' raw bytes (uint32 length, bytes), and arrays
//             'b' 'i' 'l' 'f' 'd' (uint32 count, uint32 encoding 0 stored / 1 zlib, uint32 bytes)
// All little endian. Every read is checked against the enclosing record's end first.
#include "imhap/io/fbx_read.h"
#include "imhap/io/limits.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <unordered_map>

#include <Eigen/SVD>

namespace imhap {

const FbxRecord* FbxRecord::Child(std::string_view child_name) const {
  for (const FbxRecord& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

const FbxRecord* FbxDocument::Top(std::string_view name) const {
  for (const FbxRecord& r : records)
    if (r.name == name) return &r;
  return nullptr;
}

namespace {

constexpr std::string_view kMagic("Kaydara FBX Binary  \0\x1a\0", 23);
constexpr std::size_t kHeaderBytes = 27;
constexpr std::uint32_t kMinVersion = 7100;
constexpr std::uint32_t kMaxVersion = 7700;

Error ErrorAt(const std::string& source, std::size_t offset, const std::string& what) {
  return MakeError(ErrorCode::kParse, source + ": byte " + std::to_string(offset) + ": " + what);
}

std::uint64_t LoadLE(std::string_view b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | std::uint8_t(b[at + i]);
  return v;
}

std::size_t ElementSize(char type) {
  switch (type) {
    case 'b': return 1;
    case 'i': case 'f': return 4;
    case 'l': case 'd': return 8;
    default: return 0;
  }
}

std::string Quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 64)) out += (std::uint8_t(c) < 0x20 || std::uint8_t(c) >= 0x7f) ? '?' : c;
  if (s.size() > 64) out += "...";
  return out + "'";
}

// --- the record tree ----------------------------------------------------------------------

class Parser {
 public:
  Parser(std::string_view bytes, const std::string& source, bool wide)
      : b_(bytes), source_(source), wide_(wide), header_(wide ? 25 : 13) {}

  const std::optional<Error>& error() const { return error_; }

  // records from `pos` up to and including the null record that closes the list, all within
  // `limit`; *after is the byte after that null record
  bool ReadList(std::size_t pos, std::size_t limit, int depth, bool top, std::vector<FbxRecord>* out,
                std::size_t* after) {
    while (true) {
      if (limit - pos < header_) {
        return Fail(pos, top ? "the file ends inside its top-level records (no closing null record: truncated?)"
                             : "a child list runs past its record's end (no closing null record)");
      }
      const std::uint64_t end = Field(pos, 0);
      const std::uint64_t count = Field(pos, 1);
      const std::uint64_t bytes = Field(pos, 2);
      const std::size_t name_length = std::uint8_t(b_[pos + header_ - 1]);
      if (end == 0 && count == 0 && bytes == 0 && name_length == 0) {
        *after = pos + header_;
        return true;
      }
      if (end < pos + header_ || end > limit) {
        return Fail(pos, "record end offset " + std::to_string(end) + " is outside " + (top ? "the file" : "its parent") +
                             " (bytes " + std::to_string(pos) + " to " + std::to_string(limit) + ")");
      }
      if (++records_ > kMaxFbxRecords) {
        return Fail(pos, "more than " + std::to_string(kMaxFbxRecords) + " records (imhap's limit)");
      }
      FbxRecord record;
      record.offset = pos;
      record.end = std::size_t(end);
      const std::size_t name_start = pos + header_;
      if (name_length > record.end - name_start) return Fail(pos, "record name runs past the record's end");
      record.name = b_.substr(name_start, name_length);
      const std::size_t props_start = name_start + name_length;
      if (bytes > record.end - props_start) {
        return Fail(pos, "record " + Quoted(record.name) + ": its " + std::to_string(bytes) +
                             " property bytes run past the record's end");
      }
      const std::size_t props_end = props_start + std::size_t(bytes);
      if (count > bytes / 2) {
        return Fail(pos, "record " + Quoted(record.name) + ": " + std::to_string(count) + " properties cannot fit in " +
                             std::to_string(bytes) + " bytes");
      }
      properties_ += count;
      if (properties_ > kMaxFbxProperties) {
        return Fail(pos, "record " + Quoted(record.name) + ": more than " + std::to_string(kMaxFbxProperties) +
                             " properties in the file (imhap's limit)");
      }
      record.properties.reserve(std::size_t(count));
      std::size_t p = props_start;
      for (std::uint64_t k = 0; k < count; ++k) {
        FbxProperty property;
        if (!ReadProperty(&p, props_end, &property)) return false;
        record.properties.push_back(property);
      }
      if (p != props_end) {
        return Fail(p, "record " + Quoted(record.name) + ": the properties end at byte " + std::to_string(p) +
                           ", the record says " + std::to_string(props_end));
      }
      if (props_end < record.end) {
        if (depth + 1 >= kFbxMaxDepth) {
          return Fail(pos, "records nested deeper than " + std::to_string(kFbxMaxDepth) + " levels");
        }
        std::size_t children_end = 0;
        if (!ReadList(props_end, record.end, depth + 1, false, &record.children, &children_end)) return false;
        if (children_end != record.end) {
          return Fail(children_end, "record " + Quoted(record.name) + " (at byte " + std::to_string(pos) +
                                        "): its children end at byte " + std::to_string(children_end) +
                                        ", the record says " + std::to_string(record.end));
        }
      }
      pos = record.end;
      out->push_back(std::move(record));
    }
  }

 private:
  bool Fail(std::size_t at, const std::string& what) {
    if (!error_) error_ = ErrorAt(source_, at, what);
    return false;
  }
  // field k (0 end, 1 count, 2 bytes) of the record header at `pos` (already bounds-checked)
  std::uint64_t Field(std::size_t pos, int k) const {
    return wide_ ? LoadLE(b_, pos + 8 * k, 8) : LoadLE(b_, pos + 4 * k, 4);
  }

  bool ReadProperty(std::size_t* p, std::size_t end, FbxProperty* out) {
    const std::size_t at = *p;
    if (at >= end) return Fail(at, "property past the record's property bytes");
    out->offset = at;
    out->type = b_[at];
    std::size_t q = at + 1;
    auto need = [&](std::size_t n) { return n <= end - q; };
    auto scalar = [&](int n) {
      if (!need(n)) return Fail(at, std::string("property '") + out->type + "' runs past the record's property bytes");
      const std::uint64_t v = LoadLE(b_, q, n);
      switch (out->type) {
        case 'C': out->integer = std::int64_t(std::uint8_t(v)); break;
        case 'Y': out->integer = std::int16_t(std::uint16_t(v)); break;
        case 'I': out->integer = std::int32_t(std::uint32_t(v)); break;
        case 'L': out->integer = std::int64_t(v); break;
        default: break;
      }
      if (out->type == 'F') out->number = double(std::bit_cast<float>(std::uint32_t(v)));
      else if (out->type == 'D') out->number = std::bit_cast<double>(v);
      else out->number = double(out->integer);
      q += n;
      return true;
    };
    switch (out->type) {
      case 'C': if (!scalar(1)) return false; break;
      case 'Y': if (!scalar(2)) return false; break;
      case 'I': case 'F': if (!scalar(4)) return false; break;
      case 'L': case 'D': if (!scalar(8)) return false; break;
      case 'S':
      case 'R': {
        if (!need(4)) return Fail(at, "string length runs past the record's property bytes");
        const std::uint64_t n = LoadLE(b_, q, 4);
        q += 4;
        if (!need(n)) {
          return Fail(at, "a string of " + std::to_string(n) + " bytes runs past the record's property bytes");
        }
        out->text = b_.substr(q, n);
        q += n;
        break;
      }
      case 'b': case 'i': case 'l': case 'f': case 'd': {
        if (!need(12)) return Fail(at, "array header runs past the record's property bytes");
        out->count = std::uint32_t(LoadLE(b_, q, 4));
        out->encoding = std::uint32_t(LoadLE(b_, q + 4, 4));
        const std::uint64_t length = LoadLE(b_, q + 8, 4);
        q += 12;
        const std::uint64_t values_bytes = std::uint64_t(out->count) * ElementSize(out->type);
        if (!need(length)) {
          return Fail(at, "an array of " + std::to_string(length) + " bytes runs past the record's property bytes");
        }
        if (out->encoding == 0) {
          if (length != values_bytes) {
            return Fail(at, "array of " + std::to_string(out->count) + " '" + out->type + "' values stored in " +
                                std::to_string(length) + " bytes (" + std::to_string(values_bytes) + " expected)");
          }
        } else if (out->encoding == 1) {
          // deflate cannot expand more than about 1032:1
          if (values_bytes > kFbxMaxArrayBytes || values_bytes > 1032 * length + 64) {
            return Fail(at, "compressed array of " + std::to_string(out->count) + " values in " +
                                std::to_string(length) + " bytes: too large or impossible");
          }
        } else {
          return Fail(at, "unknown array encoding " + std::to_string(out->encoding) + " (0 stored, 1 zlib)");
        }
        out->data = b_.substr(q, length);
        q += length;
        break;
      }
      default: {
        const std::uint8_t c = std::uint8_t(out->type);
        return Fail(at, "unknown property type " +
                            (c >= 0x20 && c < 0x7f ? std::string("'") + out->type + "'" : "byte " + std::to_string(c)));
      }
    }
    out->size = q - at;
    *p = q;
    return true;
  }

  std::string_view b_;
  const std::string& source_;
  bool wide_;
  std::size_t header_;
  std::optional<Error> error_;
  std::size_t records_ = 0;       // read so far, against kMaxFbxRecords
  std::uint64_t properties_ = 0;  // against kMaxFbxProperties
};

bool LooksLikeAsciiFbx(std::string_view bytes) {
  std::string_view head = bytes.substr(0, 4096);
  if (head.substr(0, 3) == "\xef\xbb\xbf") head.remove_prefix(3);
  while (!head.empty() && (head[0] == ' ' || head[0] == '\t' || head[0] == '\r' || head[0] == '\n')) head.remove_prefix(1);
  if (!head.empty() && head[0] == ';') return true;
  return head.find("FBXHeaderExtension") != std::string_view::npos || head.find("Kaydara") != std::string_view::npos ||
         head.find("FBXVersion") != std::string_view::npos;
}

}  // namespace

Expected<FbxDocument> ParseFbx(std::string_view bytes, const std::string& source) {
  if (bytes.size() < kMagic.size() || bytes.substr(0, kMagic.size()) != kMagic) {
    if (bytes.size() < kMagic.size() && !bytes.empty() && kMagic.substr(0, bytes.size()) == bytes) {
      return ErrorAt(source, bytes.size(), "the file ends inside the binary FBX header (truncated)");
    }
    if (LooksLikeAsciiFbx(bytes)) return ErrorAt(source, 0, "ASCII FBX is not supported: export binary FBX");
    return ErrorAt(source, 0, "not a binary FBX file (no \"Kaydara FBX Binary\" header)");
  }
  if (bytes.size() < kHeaderBytes) return ErrorAt(source, bytes.size(), "the file ends inside its version number (truncated)");
  FbxDocument doc;
  doc.version = std::uint32_t(LoadLE(bytes, kMagic.size(), 4));
  if (doc.version < kMinVersion || doc.version > kMaxVersion) {
    return ErrorAt(source, kMagic.size(),
                   "FBX version " + std::to_string(doc.version) + " is not supported (7100 to 7700: FBX 7.1 to 7.7)");
  }
  Parser parser(bytes, source, doc.version >= 7500);
  std::size_t after = 0;
  if (!parser.ReadList(kHeaderBytes, bytes.size(), 0, true, &doc.records, &after)) return *parser.error();
  doc.records_end = after;
  doc.footer = bytes.substr(after);
  return doc;
}

Expected<std::string> FbxArrayBytes(const FbxProperty& property, const std::string& source) {
  if (!property.is_array()) return ErrorAt(source, property.offset, std::string("property '") + property.type + "' is not an array");
  const std::size_t size = std::size_t(property.count) * ElementSize(property.type);
  if (property.encoding == 0) {
    if (property.data.size() != size) return ErrorAt(source, property.offset, "array size does not match its count");
    return std::string(property.data);
  }
  if (property.encoding != 1) return ErrorAt(source, property.offset, "unknown array encoding");
  if (size > kFbxMaxArrayBytes) return ErrorAt(source, property.offset, "compressed array too large");
  std::string out(size, '\0');
  unsigned char scratch = 0;
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return ErrorAt(source, property.offset, "zlib cannot start");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(property.data.data()));
  z.avail_in = uInt(property.data.size());
  z.next_out = size > 0 ? reinterpret_cast<Bytef*>(out.data()) : &scratch;
  z.avail_out = size > 0 ? uInt(size) : 1u;
  const int status = inflate(&z, Z_FINISH);
  const std::size_t produced = z.total_out;
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != size) {
    std::string what = status == Z_STREAM_END ? "decompresses to " + std::to_string(produced) + " bytes"
                       : status == Z_BUF_ERROR && z.avail_out == 0 ? "decompresses to more bytes"
                       : status == Z_BUF_ERROR ? "ends before its zlib stream does"
                                               : std::string("is not valid zlib data (") + (z.msg ? z.msg : "error") + ")";
    return ErrorAt(source, property.offset, "compressed array of " + std::to_string(property.count) + " '" +
                                                property.type + "' values (" + std::to_string(size) + " bytes) " + what);
  }
  return out;
}

Expected<std::vector<double>> FbxArrayNumbers(const FbxProperty& property, const std::string& source) {
  auto raw = FbxArrayBytes(property, source);
  if (!raw) return raw.error();
  const std::size_t n = property.count, size = ElementSize(property.type);
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t v = LoadLE(*raw, k * size, int(size));
    switch (property.type) {
      case 'b': out[k] = double(v & 0xff); break;
      case 'i': out[k] = double(std::int32_t(std::uint32_t(v))); break;
      case 'l': out[k] = double(std::int64_t(v)); break;
      case 'f': out[k] = double(std::bit_cast<float>(std::uint32_t(v))); break;
      default: out[k] = std::bit_cast<double>(v); break;
    }
  }
  return out;
}

// --- the skeleton -------------------------------------------------------------------------

namespace {

using Mat3 = Eigen::Matrix3d;

// "name\0\1Model" -> "name"
std::string_view ObjectName(std::string_view name_class) {
  const std::size_t cut = name_class.find('\0');
  return cut == std::string_view::npos ? name_class : name_class.substr(0, cut);
}

// the rotation nearest m (its polar factor), a proper rotation even when m mirrors
Mat3 RotationOf(const Mat3& m) {
  Eigen::JacobiSVD<Mat3> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 u = svd.matrixU();
  const Mat3 v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0.0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

Mat3 Axis(int axis, double degrees) {
  const Vec3 unit = axis == 0 ? Vec3::UnitX() : axis == 1 ? Vec3::UnitY() : Vec3::UnitZ();
  return Eigen::AngleAxisd(degrees * (kPi / 180.0), unit).toRotationMatrix();
}

// Euler angles in degrees in an FBX rotation order (0 eEulerXYZ ... 5 eEulerZYX): the order's
// first axis is applied first, R = R3 * R2 * R1
Mat3 EulerMatrix(const Vec3& degrees, int order) {
  static constexpr std::array<std::array<int, 3>, 6> kOrders = {
      {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}, {1, 0, 2}, {2, 0, 1}, {2, 1, 0}}};
  const auto& o = kOrders[std::size_t(order)];
  return Axis(o[2], degrees[o[2]]) * Axis(o[1], degrees[o[1]]) * Axis(o[0], degrees[o[0]]);
}

class Builder {
 public:
  Builder(const FbxDocument& doc, const std::string& source) : doc_(doc), source_(source) {}

  Expected<FbxCharacter> Build() {
    FbxCharacter out;
    out.version = doc_.version;
    ReadGlobalSettings(&out);
    if (auto status = ReadTemplate(); !status) return status.error();
    if (auto status = ReadObjects(); !status) return status.error();
    if (models_.empty()) {
      const FbxRecord* objects = doc_.Top("Objects");
      return ErrorAt(source_, objects ? objects->offset : doc_.records_end,
                     objects ? "the file has no Model objects (no skeleton)" : "the file has no Objects record");
    }
    if (auto status = ReadConnections(); !status) return status.error();
    std::vector<int> order;
    if (auto status = Order(&order); !status) return status.error();
    return MakeRig(order, std::move(out));
  }

 private:
  struct Model {
    const FbxRecord* record = nullptr;
    std::int64_t id = 0;
    std::string name;
    std::string type;
    int parent = -1;                  // index into models_
    std::size_t parent_connection = 0;  // byte offset of the connection to the parent
  };

  // the P record named `name` in a Properties70, nullptr if none
  static const FbxRecord* FindP(const FbxRecord* p70, std::string_view name) {
    if (!p70) return nullptr;
    for (const FbxRecord& p : p70->children) {
      if (p.name == "P" && !p.properties.empty() && p.properties[0].type == 'S' && p.properties[0].text == name) return &p;
    }
    return nullptr;
  }
  // the template's P named `name` (indexed: every Model looks there, so a linear search would
  // cost models x template properties)
  const FbxRecord* TemplateP(std::string_view name) const {
    const auto it = template_index_.find(name);
    return it == template_index_.end() ? nullptr : it->second;
  }
  // a P's value (its 5th property on), `n` numbers
  Status Numbers(const FbxRecord& p, std::string_view what, int n, double* values) const {
    if (p.properties.size() < std::size_t(4 + n)) {
      return ErrorAt(source_, p.offset, std::string(what) + ": property " + Quoted(p.properties[0].text) + " has " +
                                            std::to_string(p.properties.size() > 4 ? p.properties.size() - 4 : 0) +
                                            " values, " + std::to_string(n) + " expected");
    }
    for (int k = 0; k < n; ++k) {
      const FbxProperty& v = p.properties[std::size_t(4 + k)];
      if (!v.is_number()) {
        return ErrorAt(source_, v.offset, std::string(what) + ": property " + Quoted(p.properties[0].text) +
                                              " has a value that is not a number");
      }
      if (!std::isfinite(v.number)) {
        return ErrorAt(source_, v.offset, std::string(what) + ": property " + Quoted(p.properties[0].text) +
                                              " is not finite");
      }
      values[k] = v.number;
    }
    return Status::Ok();
  }
  // a model's property, else the template's, else `fallback`
  Status Vector(const Model& m, std::string_view name, const Vec3& fallback, Vec3* out) const {
    const FbxRecord* p = FindP(m.record->Child("Properties70"), name);
    if (!p) p = TemplateP(name);
    *out = fallback;
    if (!p) return Status::Ok();
    double v[3];
    if (auto status = Numbers(*p, "Model " + Quoted(m.name), 3, v); !status) return status;
    *out = Vec3(v[0], v[1], v[2]);
    return Status::Ok();
  }
  Status Integer(const Model& m, std::string_view name, int fallback, int* out, const FbxRecord** where) const {
    const FbxRecord* p = FindP(m.record->Child("Properties70"), name);
    if (!p) p = TemplateP(name);
    *out = fallback;
    *where = p;
    if (!p) return Status::Ok();
    double v = 0.0;
    if (auto status = Numbers(*p, "Model " + Quoted(m.name), 1, &v); !status) return status;
    *out = std::abs(v) < 1e9 ? int(v) : -1;
    return Status::Ok();
  }

  void ReadGlobalSettings(FbxCharacter* out) const {
    const FbxRecord* settings = doc_.Top("GlobalSettings");
    const FbxRecord* p70 = settings ? settings->Child("Properties70") : nullptr;
    auto number = [&](std::string_view name) -> std::optional<double> {
      const FbxRecord* p = FindP(p70, name);
      if (!p || p->properties.size() < 5 || !p->properties[4].is_number() || !std::isfinite(p->properties[4].number)) {
        return std::nullopt;
      }
      return p->properties[4].number;
    };
    if (const auto factor = number("UnitScaleFactor"); factor && *factor > 1e-9 && *factor < 1e9) {
      out->metres_per_unit = *factor / 100.0;
      out->unit_known = true;
      char text[64];
      std::snprintf(text, sizeof text, "%.10g", *factor);
      out->unit_reason = std::string("the file's UnitScaleFactor ") + text + " (cm per unit)";
    } else {
      out->metres_per_unit = 0.01;
      out->unit_reason = factor ? "the file's UnitScaleFactor is not a positive number: FBX's default, 1 cm, assumed"
                                : "no UnitScaleFactor in the file: FBX's default, 1 cm, assumed";
    }
    FbxAxes axes;
    const std::array<std::pair<std::string_view, int*>, 6> fields = {{{"UpAxis", &axes.up_axis},
                                                                      {"UpAxisSign", &axes.up_sign},
                                                                      {"FrontAxis", &axes.front_axis},
                                                                      {"FrontAxisSign", &axes.front_sign},
                                                                      {"CoordAxis", &axes.coord_axis},
                                                                      {"CoordAxisSign", &axes.coord_sign}}};
    for (const auto& [name, field] : fields) {
      if (const auto v = number(name)) {
        *field = std::abs(*v) < 1e9 ? int(*v) : -99;
        axes.stated = true;
      }
    }
    out->axes = axes;
    auto axis_name = [](int axis, int sign) {
      return std::string(sign < 0 ? "-" : "+") + (axis == 0 ? "X" : axis == 1 ? "Y" : "Z");
    };
    const bool valid = axes.up_axis >= 0 && axes.up_axis < 3 && axes.front_axis >= 0 && axes.front_axis < 3 &&
                       axes.coord_axis >= 0 && axes.coord_axis < 3 && axes.up_axis != axes.front_axis &&
                       axes.up_axis != axes.coord_axis && axes.front_axis != axes.coord_axis &&
                       std::abs(axes.up_sign) == 1 && std::abs(axes.front_sign) == 1 && std::abs(axes.coord_sign) == 1;
    const std::string stated = axes.stated ? "" : " (FBX's defaults: no axes in GlobalSettings)";
    if (!valid) {
      out->up_axis_note = "GlobalSettings' axes (UpAxis " + std::to_string(axes.up_axis) + " sign " +
                          std::to_string(axes.up_sign) + ", FrontAxis " + std::to_string(axes.front_axis) + " sign " +
                          std::to_string(axes.front_sign) + ", CoordAxis " + std::to_string(axes.coord_axis) + " sign " +
                          std::to_string(axes.coord_sign) + ") are not an axis system: not converted";
      return;
    }
    // rows: imhap's X (coord), Y (up), Z (front) in file coordinates
    Mat3 m = Mat3::Zero();
    m(0, axes.coord_axis) = axes.coord_sign;
    m(1, axes.up_axis) = axes.up_sign;
    m(2, axes.front_axis) = axes.front_sign;
    const std::string described = "up " + axis_name(axes.up_axis, axes.up_sign) + ", front " +
                                  axis_name(axes.front_axis, axes.front_sign) + ", coord " +
                                  axis_name(axes.coord_axis, axes.coord_sign) + stated;
    if (m.determinant() < 0.0) {
      out->up_axis_note = described + ": a left-handed axis system, which no rotation turns into imhap's: not converted";
      return;
    }
    out->yup_from_file = Quat(m).normalized();
    out->up_axis_note = described + (out->yup_from_file.angularDistance(Quat::Identity()) < 1e-12
                                         ? ": imhap's own axes"
                                         : ": yup_from_file turns it Y up, +Z front");
  }

  // Definitions' Model template (FbxNode): defaults of the Models' properties
  Status ReadTemplate() {
    const FbxRecord* definitions = doc_.Top("Definitions");
    if (!definitions) return Status::Ok();
    for (const FbxRecord& type : definitions->children) {
      if (type.name != "ObjectType" || type.properties.empty() || type.properties[0].text != "Model") continue;
      for (const FbxRecord& t : type.children) {
        if (t.name == "PropertyTemplate" && !t.properties.empty() && t.properties[0].text == "FbxNode") {
          template_ = t.Child("Properties70");
          if (template_) {
            for (const FbxRecord& p : template_->children) {
              // the first P of a name, as FindP finds it
              if (p.name == "P" && !p.properties.empty() && p.properties[0].type == 'S') {
                template_index_.emplace(p.properties[0].text, &p);
              }
            }
          }
          return Status::Ok();
        }
      }
    }
    return Status::Ok();
  }

  Status ReadObjects() {
    const FbxRecord* objects = doc_.Top("Objects");
    if (!objects) return Status::Ok();
    for (const FbxRecord& object : objects->children) {
      const bool model = object.name == "Model";
      if (object.properties.empty() || object.properties[0].type != 'L') {
        if (model) return ErrorAt(source_, object.offset, "a Model with no 64-bit id");
        continue;
      }
      const std::int64_t id = object.properties[0].integer;
      const auto [it, inserted] = objects_.emplace(id, Object{object.offset, -1});
      if (!inserted) {
        return ErrorAt(source_, object.offset, "object id " + std::to_string(id) + " is used twice (first at byte " +
                                                   std::to_string(it->second.offset) + ")");
      }
      if (!model) continue;
      if (id == 0) return ErrorAt(source_, object.offset, "a Model with id 0 (the scene root's)");
      if (object.properties.size() < 2 || object.properties[1].type != 'S') {
        return ErrorAt(source_, object.offset, "Model " + std::to_string(id) + " has no name");
      }
      Model m;
      m.record = &object;
      m.id = id;
      m.name = std::string(ObjectName(object.properties[1].text));
      if (object.properties.size() >= 3 && object.properties[2].type == 'S') m.type = std::string(object.properties[2].text);
      it->second.model = int(models_.size());
      models_.push_back(std::move(m));
    }
    return Status::Ok();
  }

  int ModelOf(std::int64_t id) const {
    const auto it = objects_.find(id);
    return it == objects_.end() ? -1 : it->second.model;
  }

  Status ReadConnections() {
    const FbxRecord* connections = doc_.Top("Connections");
    if (!connections) return Status::Ok();  // every Model a root
    for (const FbxRecord& c : connections->children) {
      if (c.name != "C") continue;
      if (c.properties.size() < 3 || c.properties[0].type != 'S' || c.properties[1].type != 'L' ||
          c.properties[2].type != 'L') {
        return ErrorAt(source_, c.offset, "a connection (C) needs a type and two 64-bit ids");
      }
      if (c.properties[0].text != "OO") continue;
      const int child = ModelOf(c.properties[1].integer);
      const int parent = c.properties[2].integer == 0 ? -1 : ModelOf(c.properties[2].integer);
      if (child < 0 || (parent < 0 && c.properties[2].integer != 0)) continue;  // not Model to Model (or root)
      if (parent < 0) continue;  // to the scene root
      Model& m = models_[std::size_t(child)];
      if (m.parent == parent) continue;  // the same connection twice
      if (m.parent >= 0) {
        return ErrorAt(source_, c.offset, "Model " + Quoted(m.name) + " has a second parent Model, " +
                                              Quoted(models_[std::size_t(parent)].name) + " (the first, " +
                                              Quoted(models_[std::size_t(m.parent)].name) + ", at byte " +
                                              std::to_string(m.parent_connection) + ")");
      }
      m.parent = parent;
      m.parent_connection = c.offset;
    }
    return Status::Ok();
  }

  // parents before children, otherwise the file's order; a cycle is an error
  Status Order(std::vector<int>* order) const {
    std::vector<std::uint8_t> state(models_.size(), 0);  // 0 new, 1 on the current chain, 2 placed
    std::vector<int> chain;
    for (std::size_t start = 0; start < models_.size(); ++start) {
      chain.clear();
      int m = int(start);
      while (m >= 0 && state[std::size_t(m)] == 0) {
        state[std::size_t(m)] = 1;
        chain.push_back(m);
        m = models_[std::size_t(m)].parent;
      }
      if (m >= 0 && state[std::size_t(m)] == 1) {
        return ErrorAt(source_, models_[std::size_t(m)].parent_connection,
                       "the Model hierarchy has a cycle through " + Quoted(models_[std::size_t(m)].name));
      }
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        state[std::size_t(*it)] = 2;
        order->push_back(*it);
      }
    }
    return Status::Ok();
  }

  // A Model's local transform by the FBX formula
  //   T * Roff * Rp * Rpre * R * Rpost^-1 * Rp^-1 * Soff * Sp * S * Sp^-1
  // as its translation (the origin's place in the parent), rotation part and scaling.
  struct Local {
    Vec3 translation;
    Mat3 rotation;
    Vec3 scaling;
    int inherit = 0;
  };
  Status LocalOf(const Model& m, Local* out) const {
    Vec3 t, r, s, roff, rp, soff, sp, pre, post;
    if (auto st = Vector(m, "Lcl Translation", Vec3::Zero(), &t); !st) return st;
    if (auto st = Vector(m, "Lcl Rotation", Vec3::Zero(), &r); !st) return st;
    if (auto st = Vector(m, "Lcl Scaling", Vec3::Ones(), &s); !st) return st;
    if (auto st = Vector(m, "RotationOffset", Vec3::Zero(), &roff); !st) return st;
    if (auto st = Vector(m, "RotationPivot", Vec3::Zero(), &rp); !st) return st;
    if (auto st = Vector(m, "ScalingOffset", Vec3::Zero(), &soff); !st) return st;
    if (auto st = Vector(m, "ScalingPivot", Vec3::Zero(), &sp); !st) return st;
    if (auto st = Vector(m, "PreRotation", Vec3::Zero(), &pre); !st) return st;
    if (auto st = Vector(m, "PostRotation", Vec3::Zero(), &post); !st) return st;
    int active = 0, order = 0, inherit = 0;
    const FbxRecord* where = nullptr;
    if (auto st = Integer(m, "RotationActive", 0, &active, &where); !st) return st;
    if (auto st = Integer(m, "InheritType", 0, &inherit, &where); !st) return st;
    if (inherit < 0 || inherit > 2) {
      return ErrorAt(source_, where ? where->offset : m.record->offset,
                     "Model " + Quoted(m.name) + ": InheritType " + std::to_string(inherit) + " (0 RrSs, 1 RSrs, 2 Rrs)");
    }
    if (auto st = Integer(m, "RotationOrder", 0, &order, &where); !st) return st;
    // as the FBX SDK documents (and Blender reads): without RotationActive, the rotation order
    // and the pre- and post-rotation are ignored
    if (!active) {
      order = 0;
      pre = post = Vec3::Zero();
    } else if (order < 0 || order > 5) {
      return ErrorAt(source_, where ? where->offset : m.record->offset,
                     "Model " + Quoted(m.name) + ": RotationOrder " + std::to_string(order) +
                         (order == 6 ? " (eSphericXYZ) is not supported" : " is not an FBX rotation order (0 to 5)"));
    }
    const Mat3 rotation = EulerMatrix(pre, 0) * EulerMatrix(r, order) * EulerMatrix(post, 0).transpose();
    const Mat3 scaling = s.asDiagonal();
    // T Roff Rp [rotation] Rp^-1 Soff Sp [scaling] Sp^-1: the origin lands at
    out->translation = t + roff + rp - rotation * rp + rotation * (soff + sp - scaling * sp);
    out->rotation = rotation;
    out->scaling = s;
    out->inherit = inherit;
    return Status::Ok();
  }

  Expected<FbxCharacter> MakeRig(const std::vector<int>& order, FbxCharacter out) const {
    const std::size_t n = models_.size();
    std::vector<int> joint_of(n, -1);
    std::vector<Vec3> position(n);
    std::vector<Mat3> linear(n), orientation(n);
    std::vector<Vec3> scaling(n);
    out.rig.name = std::filesystem::path(source_).stem().string();
    for (int mi : order) {
      const Model& m = models_[std::size_t(mi)];
      Local local;
      if (auto st = LocalOf(m, &local); !st) return st.error();
      Vec3 p = local.translation;
      Mat3 l = local.rotation * Mat3(local.scaling.asDiagonal());
      if (m.parent >= 0) {
        const std::size_t q = std::size_t(m.parent);
        p = position[q] + linear[q] * local.translation;
        if (local.inherit == 1) {  // RSrs: the plain product
          l = linear[q] * l;
        } else {
          // RrSs: the parent's world rotation, the local rotation, the parent's world scaling
          // (what is left of its world matrix once its rotation is taken off), the local scaling;
          // Rrs: the same without the parent's own local scaling
          Mat3 parent_scaling = orientation[q].transpose() * linear[q];
          if (local.inherit == 2) parent_scaling = parent_scaling * Mat3(scaling[q].cwiseInverse().asDiagonal());
          l = orientation[q] * local.rotation * parent_scaling * Mat3(local.scaling.asDiagonal());
        }
      }
      if (!p.allFinite() || !l.allFinite()) {
        return ErrorAt(source_, m.record->offset, "Model " + Quoted(m.name) + ": its world transform is not finite");
      }
      position[std::size_t(mi)] = p;
      linear[std::size_t(mi)] = l;
      scaling[std::size_t(mi)] = local.scaling;
      orientation[std::size_t(mi)] = RotationOf(l);
      if (!orientation[std::size_t(mi)].allFinite()) {
        return ErrorAt(source_, m.record->offset, "Model " + Quoted(m.name) + ": its world rotation is not finite");
      }

      RigJoint joint;
      joint.name = m.name;
      const Quat world(orientation[std::size_t(mi)]);
      if (m.parent < 0) {
        joint.rest_translation = p;
        joint.rest_rotation = world.normalized();
      } else {
        const std::size_t q = std::size_t(m.parent);
        joint.parent = joint_of[q];
        const Quat parent_inverse = Quat(orientation[q]).normalized().conjugate();
        joint.rest_translation = parent_inverse * (p - position[q]);
        joint.rest_rotation = (parent_inverse * world).normalized();
      }
      joint_of[std::size_t(mi)] = out.rig.size();
      out.rig.joints.push_back(std::move(joint));
      out.model_ids.push_back(m.id);
      out.model_types.push_back(m.type);
    }
    return out;
  }

  struct Object {
    std::size_t offset = 0;
    int model = -1;  // index into models_, -1 for other objects
  };

  const FbxDocument& doc_;
  const std::string& source_;
  const FbxRecord* template_ = nullptr;
  std::unordered_map<std::string_view, const FbxRecord*> template_index_;  // the template's Ps by name
  std::unordered_map<std::int64_t, Object> objects_;
  std::vector<Model> models_;
};

}  // namespace

Expected<FbxCharacter> ReadFbxCharacter(std::string_view bytes, const std::string& source) {
  auto doc = ParseFbx(bytes, source);
  if (!doc) return doc.error();
  return Builder(*doc, source).Build();
}

}  // namespace imhap
