#include "imhap/io/clip_json.h"

#include <charconv>
#include <cmath>
#include <initializer_list>
#include <string_view>

#include "imhap/core/format.h"
#include "imhap/core/zmp.h"
#include "json_util.h"

namespace imhap {
namespace {

using detail::FieldError;
using detail::GetNumber;
using detail::GetVec3;
using detail::Json;
using detail::Member;
using detail::Round9;
using detail::Vec3Json;

Json SkeletonJson(const Skeleton& sk) {
  Json j;
  j["name"] = sk.name;
  if (!sk.description.empty()) j["description"] = sk.description;
  j["stature"] = Round9(sk.stature);
  j["total_mass"] = Round9(sk.total_mass);
  j["foot_breadth"] = Round9(sk.foot_breadth);
  j["root_rest_position"] = Vec3Json(sk.root_rest_position);
  Json joints = Json::array();
  for (int i = 0; i < kJointCount; ++i) {
    Json joint;
    joint["name"] = kJointNames[i];
    joint["parent"] = kJointParents[i] < 0 ? Json(nullptr) : Json(kJointNames[kJointParents[i]]);
    joint["offset"] = Vec3Json(sk.offsets[i]);
    joint["segment"] = kSegmentNames[i];
    joint["segment_length"] = Round9(sk.segment_length[i]);
    joint["segment_mass"] = Round9(sk.segment_mass[i]);
    joint["segment_com"] = Vec3Json(sk.segment_com[i]);
    joints.push_back(joint);
  }
  j["joints"] = joints;
  Json sites = Json::array();
  for (int s = 0; s < kSiteCount; ++s) {
    sites.push_back(Json{{"name", kSiteNames[s]}, {"joint", kJointNames[Index(kSiteJoints[s])]},
                         {"offset", Vec3Json(sk.site_offsets[s])}});
  }
  j["sites"] = sites;
  return j;
}

// appends a number as JSON: rounded to 1e-9, shortest round-trip form, "1.0" not "1"
void AppendNumber(std::string* out, double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, Round9(v));
  const std::string_view text(buffer, std::size_t(result.ptr - buffer));
  out->append(text);
  if (text.find_first_of(".e") == std::string_view::npos) out->append(".0");
}

void AppendArray(std::string* out, std::initializer_list<double> values) {
  out->push_back('[');
  bool first = true;
  for (double v : values) {
    if (!first) out->push_back(',');
    first = false;
    AppendNumber(out, v);
  }
  out->push_back(']');
}

void AppendKey(std::string* out, std::string_view key) {
  out->push_back('"');
  out->append(key);
  out->append("\":");
}

// one frame as a single line of JSON; written by hand because it is the bulk of every file
void AppendFrame(const Clip& clip, const ClipFrame& f, const Vec3& zmp, std::string* out) {
  out->append("{\"time\":");
  AppendNumber(out, f.time);
  out->append(",\"motion\":");
  out->append(std::to_string(f.motion));
  out->append(",\"phase\":");
  const MotionRecord& motion = clip.motions.at(f.motion);
  if (f.phase < int(motion.phases.size())) {
    out->append(Json(motion.phases[f.phase]).dump());
  } else {
    out->append(std::to_string(f.phase));
  }
  out->append(",\"root_translation\":");
  const Vec3& r = f.pose.root_translation;
  AppendArray(out, {r.x(), r.y(), r.z()});
  out->append(",\"rotations\":{");
  for (int i = 0; i < kJointCount; ++i) {
    if (i) out->push_back(',');
    AppendKey(out, kJointNames[i]);
    // glTF order x, y, z, w; the sign is fixed so that w >= 0
    const Quat& q = f.pose.rotations[i];
    const double sign = q.w() < 0 ? -1.0 : 1.0;
    AppendArray(out, {sign * q.x(), sign * q.y(), sign * q.z(), sign * q.w()});
  }
  out->append("},\"positions\":{");
  for (int i = 0; i < kJointCount; ++i) {
    if (i) out->push_back(',');
    AppendKey(out, kJointNames[i]);
    const Vec3& p = f.model.joint_positions[i];
    AppendArray(out, {p.x(), p.y(), p.z()});
  }
  for (int s = 0; s < kSiteCount; ++s) {
    out->push_back(',');
    AppendKey(out, kSiteNames[s]);
    const Vec3& p = f.model.site_positions[s];
    AppendArray(out, {p.x(), p.y(), p.z()});
  }
  out->append("},\"com\":");
  AppendArray(out, {f.com.x(), f.com.y(), f.com.z()});
  // the zero-moment point (zmp.h), null where it does not exist
  out->append(",\"zmp\":");
  if (std::isfinite(zmp.x()) && std::isfinite(zmp.z())) {
    AppendArray(out, {zmp.x(), 0.0, zmp.z()});
  } else {
    out->append("null");
  }
  out->append(",\"contacts\":[");
  bool first = true;
  for (int s = 0; s < kSiteCount; ++s) {
    if (!HasContact(f, Site(s))) continue;
    if (!first) out->push_back(',');
    first = false;
    out->push_back('"');
    out->append(kSiteNames[s]);
    out->push_back('"');
  }
  out->append("]}");
}

}  // namespace

std::string ClipToJson(const Clip& clip) {
  Json j;
  j["format"] = "imhap-clip";
  j["version"] = 1;
  j["units"] = Json{{"length", "m"}, {"mass", "kg"}, {"time", "s"}, {"angle", "deg"},
                    {"rotation", "unit quaternion [x, y, z, w]"}};
  j["frame"] = Json{{"up", "+Y"}, {"forward", "+Z"}, {"left", "+X"}};
  j["fps"] = clip.fps;
  j["frame_count"] = clip.frames.size();
  j["duration"] = Round9(clip.duration());
  j["skeleton"] = SkeletonJson(clip.skeleton);
  Json motions = Json::array();
  for (const MotionRecord& m : clip.motions) {
    Json jm;
    jm["motion"] = m.motion;
    jm["first_frame"] = m.first_frame;
    jm["last_frame"] = m.last_frame;
    jm["quasi_static"] = m.quasi_static;
    jm["dynamic"] = m.dynamic;
    detail::WriteParameters(&jm, m.parameters, Json());
    jm["phases"] = m.phases;
    Json targets = Json::array();
    for (const ComTarget& t : m.com_targets) {
      targets.push_back(Json{{"keyframe", t.keyframe}, {"frame", t.frame}, {"point", Vec3Json(t.point)},
                             {"description", t.description}});
    }
    jm["com_targets"] = targets;
    jm["notes"] = m.notes;
    // where the motion leaves the character on the floor, and the foot to lead with next
    jm["end_position"] = Vec3Json(m.end_position);
    jm["end_heading_deg"] = Round9(RadiansToDegrees(m.end_heading));
    jm["next_lead"] = m.next_lead;
    motions.push_back(jm);
  }
  j["motions"] = motions;
  Json keyframes = Json::array();
  for (const Keyframe& k : clip.keyframes) {
    keyframes.push_back(Json{{"frame", k.frame}, {"name", k.name}, {"motion", k.motion}});
  }
  j["keyframes"] = keyframes;
  Json chairs = Json::array();
  for (const Chair& c : clip.chairs) {
    chairs.push_back(Json{{"seat_front", Vec3Json(c.seat_front)}, {"depth", Round9(c.depth)},
                          {"width", Round9(c.width)}, {"facing", Round9(RadiansToDegrees(c.facing))}});
  }
  j["chairs"] = chairs;
  j["frames"] = Json::array();
  // the header is indented; each frame stays on one line so that files remain easy to scan
  const std::string header = j.dump(2);
  const std::string placeholder = "\"frames\": []";
  const std::size_t at = header.rfind(placeholder);
  std::string text;
  text.reserve(header.size() + clip.frames.size() * 2600);
  text.append(header, 0, at);
  text += "\"frames\": [";
  const std::vector<Vec3> zmp = ComputeZmp(clip);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    text += i ? ",\n    " : "\n    ";
    AppendFrame(clip, clip.frames[i], zmp[i], &text);
  }
  text += clip.frames.empty() ? "]" : "\n  ]";
  text.append(header, at + placeholder.size(), std::string::npos);
  text += "\n";
  return text;
}

Expected<Clip> ClipFromJson(std::string_view text, const std::string& source) {
  auto parsed = detail::ParseJson(text, source);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  if (!j.is_object()) return FieldError(source, "(top level)", "expected an object");
  const Json* format = Member(j, "format");
  if (!format || *format != "imhap-clip") {
    return FieldError(source, "format", "expected \"imhap-clip\" (is this an imhap clip file?)");
  }
  Clip clip;
  const Json* fps = Member(j, "fps");
  if (!fps) return FieldError(source, "fps", "missing");
  auto fps_value = GetNumber(*fps, source, "fps");
  if (!fps_value) return fps_value.error();
  if (*fps_value <= 0) return FieldError(source, "fps", "must be positive");
  clip.fps = *fps_value;

  // skeleton
  const Json* sk = Member(j, "skeleton");
  if (!sk || !sk->is_object()) return FieldError(source, "skeleton", "missing or not an object");
  Skeleton& s = clip.skeleton;
  if (const Json* name = Member(*sk, "name"); name && name->is_string()) s.name = name->get<std::string>();
  if (const Json* d = Member(*sk, "description"); d && d->is_string()) s.description = d->get<std::string>();
  for (auto [key, target] : {std::pair{"stature", &s.stature}, std::pair{"total_mass", &s.total_mass},
                             std::pair{"foot_breadth", &s.foot_breadth}}) {
    const Json* v = Member(*sk, key);
    if (!v) return FieldError(source, std::string("skeleton.") + key, "missing");
    auto x = GetNumber(*v, source, std::string("skeleton.") + key);
    if (!x) return x.error();
    *target = *x;
  }
  if (const Json* rest = Member(*sk, "root_rest_position")) {
    auto v = GetVec3(*rest, source, "skeleton.root_rest_position");
    if (!v) return v.error();
    s.root_rest_position = *v;
  }
  const Json* joints = Member(*sk, "joints");
  if (!joints || !joints->is_array() || joints->size() != kJointCount) {
    return FieldError(source, "skeleton.joints", "expected an array of the " + std::to_string(kJointCount) + " LOA 1 joints");
  }
  for (int i = 0; i < kJointCount; ++i) {
    const Json& jj = (*joints)[i];
    const std::string path = "skeleton.joints[" + std::to_string(i) + "]";
    const Json* name = Member(jj, "name");
    if (!name || !name->is_string()) return FieldError(source, path + ".name", "missing or not a string");
    const auto joint = FindJoint(name->get<std::string>());
    if (!joint || Index(*joint) != i) {
      return FieldError(source, path + ".name", "'" + name->get<std::string>() + "' is not the LOA 1 joint expected here ('" +
                                                    std::string(kJointNames[i]) + "')");
    }
    const Json* offset = Member(jj, "offset");
    const Json* mass = Member(jj, "segment_mass");
    const Json* com = Member(jj, "segment_com");
    const Json* length = Member(jj, "segment_length");
    if (!offset || !mass || !com || !length) return FieldError(source, path, "needs offset, segment_length, segment_mass and segment_com");
    auto o = GetVec3(*offset, source, path + ".offset");
    auto m = GetNumber(*mass, source, path + ".segment_mass");
    auto c = GetVec3(*com, source, path + ".segment_com");
    auto l = GetNumber(*length, source, path + ".segment_length");
    if (!o) return o.error();
    if (!m) return m.error();
    if (!c) return c.error();
    if (!l) return l.error();
    s.offsets[i] = *o;
    s.segment_mass[i] = *m;
    s.segment_com[i] = *c;
    s.segment_length[i] = *l;
  }
  double segments = 0.0;
  for (double m : s.segment_mass) {
    if (m < 0.0) return FieldError(source, "skeleton.joints", "a segment mass is negative");
    segments += m;
  }
  if (!(segments > 0.0) || std::abs(segments - s.total_mass) > 1e-6 * std::max(1.0, segments)) {
    return FieldError(source, "skeleton.total_mass", FormatNumber(s.total_mass) +
                                                         " kg is not the sum of the segment masses (" +
                                                         FormatNumber(segments) + " kg), which must be positive");
  }
  const Json* sites = Member(*sk, "sites");
  if (!sites || !sites->is_array()) return FieldError(source, "skeleton.sites", "missing or not an array");
  for (std::size_t i = 0; i < sites->size(); ++i) {
    const Json& js = (*sites)[i];
    const std::string path = "skeleton.sites[" + std::to_string(i) + "]";
    const Json* name = Member(js, "name");
    const Json* offset = Member(js, "offset");
    if (!name || !name->is_string() || !offset) return FieldError(source, path, "needs name and offset");
    const auto site = FindSite(name->get<std::string>());
    if (!site) return FieldError(source, path + ".name", "unknown site '" + name->get<std::string>() + "'");
    auto o = GetVec3(*offset, source, path + ".offset");
    if (!o) return o.error();
    s.site_offsets[Index(*site)] = *o;
  }

  // motions
  const Json* motions = Member(j, "motions");
  if (!motions || !motions->is_array() || motions->empty()) return FieldError(source, "motions", "expected a non-empty array");
  for (std::size_t i = 0; i < motions->size(); ++i) {
    const Json& jm = (*motions)[i];
    const std::string path = "motions[" + std::to_string(i) + "]";
    MotionRecord m;
    const Json* name = Member(jm, "motion");
    const Json* first = Member(jm, "first_frame");
    const Json* last = Member(jm, "last_frame");
    if (!name || !name->is_string() || !first || !first->is_number_integer() || !last || !last->is_number_integer()) {
      return FieldError(source, path, "needs motion, first_frame and last_frame");
    }
    m.motion = name->get<std::string>();
    m.first_frame = first->get<int>();
    m.last_frame = last->get<int>();
    if (const Json* q = Member(jm, "quasi_static"); q && q->is_boolean()) m.quasi_static = q->get<bool>();
    if (const Json* d = Member(jm, "dynamic"); d && d->is_boolean()) m.dynamic = d->get<bool>();
    if (const Json* phases = Member(jm, "phases"); phases && phases->is_array()) {
      for (const Json& p : *phases) {
        if (p.is_string()) m.phases.push_back(p.get<std::string>());
      }
    }
    if (const Json* params = Member(jm, "parameters"); params && params->is_object()) {
      for (auto it = params->begin(); it != params->end(); ++it) {
        RecordedParameter p;
        p.name = it.key();
        if (it->is_number()) p.value = it->get<double>();
        if (it->is_string()) p.choice = it->get<std::string>();
        m.parameters.push_back(p);
      }
    }
    if (const Json* targets = Member(jm, "com_targets"); targets && targets->is_array()) {
      for (std::size_t t = 0; t < targets->size(); ++t) {
        const Json& jt = (*targets)[t];
        const std::string tpath = path + ".com_targets[" + std::to_string(t) + "]";
        ComTarget target;
        const Json* frame = Member(jt, "frame");
        const Json* point = Member(jt, "point");
        if (!frame || !frame->is_number_integer() || !point) return FieldError(source, tpath, "needs frame and point");
        target.frame = frame->get<int>();
        auto pt = GetVec3(*point, source, tpath + ".point");
        if (!pt) return pt.error();
        target.point = *pt;
        if (const Json* k = Member(jt, "keyframe"); k && k->is_string()) target.keyframe = k->get<std::string>();
        if (const Json* d = Member(jt, "description"); d && d->is_string()) target.description = d->get<std::string>();
        m.com_targets.push_back(target);
      }
    }
    if (const Json* notes = Member(jm, "notes"); notes && notes->is_array()) {
      for (const Json& n : *notes) {
        if (n.is_string()) m.notes.push_back(n.get<std::string>());
      }
    }
    // placement (optional: files of earlier versions have none)
    if (const Json* end = Member(jm, "end_position")) {
      auto v = GetVec3(*end, source, path + ".end_position");
      if (!v) return v.error();
      m.end_position = *v;
    }
    if (const Json* heading = Member(jm, "end_heading_deg")) {
      auto v = detail::GetNumber(*heading, source, path + ".end_heading_deg");
      if (!v) return v.error();
      m.end_heading = DegreesToRadians(*v);
    }
    if (const Json* lead = Member(jm, "next_lead"); lead && lead->is_string()) m.next_lead = lead->get<std::string>();
    clip.motions.push_back(m);
  }
  if (const Json* keyframes = Member(j, "keyframes"); keyframes && keyframes->is_array()) {
    for (const Json& jk : *keyframes) {
      Keyframe k;
      if (const Json* f = Member(jk, "frame"); f && f->is_number_integer()) k.frame = f->get<int>();
      if (const Json* n = Member(jk, "name"); n && n->is_string()) k.name = n->get<std::string>();
      if (const Json* m = Member(jk, "motion"); m && m->is_number_integer()) k.motion = m->get<int>();
      clip.keyframes.push_back(k);
    }
  }
  if (const Json* chairs = Member(j, "chairs"); chairs && chairs->is_array()) {
    for (std::size_t i = 0; i < chairs->size(); ++i) {
      const Json& jc = (*chairs)[i];
      Chair c;
      if (const Json* front = Member(jc, "seat_front")) {
        auto v = GetVec3(*front, source, "chairs[" + std::to_string(i) + "].seat_front");
        if (!v) return v.error();
        c.seat_front = *v;
      }
      if (const Json* d = Member(jc, "depth"); d && d->is_number()) c.depth = d->get<double>();
      if (const Json* w = Member(jc, "width"); w && w->is_number()) c.width = w->get<double>();
      if (const Json* f = Member(jc, "facing"); f && f->is_number()) c.facing = DegreesToRadians(f->get<double>());
      clip.chairs.push_back(c);
    }
  }

  // frames
  const Json* frames = Member(j, "frames");
  if (!frames || !frames->is_array()) return FieldError(source, "frames", "missing or not an array");
  clip.frames.reserve(frames->size());
  for (std::size_t i = 0; i < frames->size(); ++i) {
    const Json& jf = (*frames)[i];
    const std::string path = "frames[" + std::to_string(i) + "]";
    ClipFrame f;
    const Json* time = Member(jf, "time");
    if (!time) return FieldError(source, path + ".time", "missing");
    auto t = GetNumber(*time, source, path + ".time");
    if (!t) return t.error();
    f.time = *t;
    const Json* motion = Member(jf, "motion");
    if (!motion || !motion->is_number_integer() || motion->get<int>() < 0 ||
        motion->get<std::size_t>() >= clip.motions.size()) {
      return FieldError(source, path + ".motion", "expected the index of one of the motions");
    }
    f.motion = motion->get<int>();
    if (const Json* phase = Member(jf, "phase"); phase && phase->is_string()) {
      const auto& phases = clip.motions[f.motion].phases;
      for (std::size_t p = 0; p < phases.size(); ++p) {
        if (phases[p] == phase->get<std::string>()) f.phase = int(p);
      }
    }
    const Json* root = Member(jf, "root_translation");
    if (!root) return FieldError(source, path + ".root_translation", "missing");
    auto r = GetVec3(*root, source, path + ".root_translation");
    if (!r) return r.error();
    f.pose.root_translation = *r;
    const Json* rotations = Member(jf, "rotations");
    const Json* positions = Member(jf, "positions");
    if (!rotations || !rotations->is_object()) return FieldError(source, path + ".rotations", "missing or not an object");
    if (!positions || !positions->is_object()) return FieldError(source, path + ".positions", "missing or not an object");
    for (int k = 0; k < kJointCount; ++k) {
      const std::string name(kJointNames[k]);
      const Json* q = Member(*rotations, name.c_str());
      if (!q || !q->is_array() || q->size() != 4) return FieldError(source, path + ".rotations." + name, "expected [x, y, z, w]");
      double c[4];
      for (int e = 0; e < 4; ++e) {
        auto x = GetNumber((*q)[e], source, path + ".rotations." + name);
        if (!x) return x.error();
        c[e] = *x;
      }
      const Quat quat(c[3], c[0], c[1], c[2]);
      if (std::abs(quat.norm() - 1.0) > 1e-6) return FieldError(source, path + ".rotations." + name, "is not a unit quaternion");
      f.pose.rotations[k] = quat.normalized();
      const Json* p = Member(*positions, name.c_str());
      if (!p) return FieldError(source, path + ".positions." + name, "missing");
      auto v = GetVec3(*p, source, path + ".positions." + name);
      if (!v) return v.error();
      f.model.joint_positions[k] = *v;
    }
    for (int k = 0; k < kSiteCount; ++k) {
      const std::string name(kSiteNames[k]);
      const Json* p = Member(*positions, name.c_str());
      if (!p) return FieldError(source, path + ".positions." + name, "missing");
      auto v = GetVec3(*p, source, path + ".positions." + name);
      if (!v) return v.error();
      f.model.site_positions[k] = *v;
    }
    // world orientations follow from the local rotations
    ModelPose fk;
    ForwardKinematics(clip.skeleton, f.pose, &fk);
    f.model.joint_orientations = fk.joint_orientations;
    const Json* com = Member(jf, "com");
    if (!com) return FieldError(source, path + ".com", "missing");
    auto c = GetVec3(*com, source, path + ".com");
    if (!c) return c.error();
    f.com = *c;
    // optional; recomputed from the positions wherever it is needed, so only its form is checked
    if (const Json* zmp = Member(jf, "zmp"); zmp && !zmp->is_null()) {
      auto z = GetVec3(*zmp, source, path + ".zmp");
      if (!z) return z.error();
    }
    const Json* contacts = Member(jf, "contacts");
    if (!contacts || !contacts->is_array()) return FieldError(source, path + ".contacts", "missing or not an array");
    for (const Json& name : *contacts) {
      const auto site = name.is_string() ? FindSite(name.get<std::string>()) : std::nullopt;
      if (!site) return FieldError(source, path + ".contacts", "unknown site " + name.dump());
      f.contacts |= ContactBit(*site);
    }
    clip.frames.push_back(f);
  }
  return clip;
}

}  // namespace imhap
