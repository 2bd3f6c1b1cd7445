#include "imhap/io/bvh.h"
#include "imhap/io/limits.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace imhap {
namespace {

// joints: R = Rx(a) * Rz(b) * Ry(c), flexion first so that it may exceed 90 degrees; returns
// (a, b, c) in radians
Vec3 EulerXZY(const Quat& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double b = std::asin(std::clamp(-r(0, 1), -1.0, 1.0));
  if (std::abs(r(0, 1)) > 1.0 - 1e-12) {  // gimbal lock: put everything in x
    return Vec3(std::atan2(-r(1, 2), r(2, 2)), b, 0.0);
  }
  return Vec3(std::atan2(r(2, 1), r(1, 1)), b, std::atan2(r(0, 2), r(0, 0)));
}

// the root: R = Ry(a) * Rx(b) * Rz(c), heading first; returns (a, b, c) in radians
Vec3 EulerYXZ(const Quat& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double b = std::asin(std::clamp(-r(1, 2), -1.0, 1.0));
  if (std::abs(r(1, 2)) > 1.0 - 1e-12) {  // gimbal lock: put everything in y
    return Vec3(std::atan2(-r(2, 0), r(0, 0)), b, 0.0);
  }
  return Vec3(std::atan2(r(0, 2), r(2, 2)), b, std::atan2(r(1, 0), r(1, 1)));
}

double Unwrap(double angle, double previous) {
  return angle + 2.0 * kPi * std::round((previous - angle) / (2.0 * kPi));
}

// fixed decimals: 6 for centimetres and degrees, 8 for metres (both 1e-8 m)
void AppendNumber(std::string* out, double v, int decimals) {
  char buffer[48];
  const double tiny = 0.5 * std::pow(10.0, -decimals);
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, std::abs(v) < tiny ? 0.0 : v);
  *out += buffer;
}

void AppendVec(std::string* out, const Vec3& v, double scale, int decimals = 6) {
  AppendNumber(out, v.x() * scale, decimals);
  *out += ' ';
  AppendNumber(out, v.y() * scale, decimals);
  *out += ' ';
  AppendNumber(out, v.z() * scale, decimals);
}

int DecimalsFor(double scale) { return scale == 1.0 ? 8 : 6; }

// the End Site of each leaf joint
int EndSiteOf(int joint) {
  switch (Joint(joint)) {
    case Joint::kLMetatarsophalangeal: return Index(Site::kLToeTip);
    case Joint::kRMetatarsophalangeal: return Index(Site::kRToeTip);
    case Joint::kLRadiocarpal: return Index(Site::kLHandTip);
    case Joint::kRRadiocarpal: return Index(Site::kRHandTip);
    case Joint::kSkullbase: return Index(Site::kSkullTip);
    default: return -1;
  }
}

void WriteJoint(const Skeleton& sk, int joint, int depth, double scale, std::string* out) {
  const std::string indent(depth, '\t');
  *out += indent + (joint == 0 ? "ROOT " : "JOINT ") + std::string(kJointNames[joint]) + "\n" + indent + "{\n";
  *out += indent + "\tOFFSET ";
  AppendVec(out, joint == 0 ? Vec3::Zero() : sk.offsets[joint], scale, DecimalsFor(scale));
  *out += "\n" + indent + (joint == 0 ? "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"
                                      : "\tCHANNELS 3 Xrotation Zrotation Yrotation\n");
  for (int child = joint + 1; child < kJointCount; ++child) {
    if (kJointParents[child] == joint) WriteJoint(sk, child, depth + 1, scale, out);
  }
  if (const int site = EndSiteOf(joint); site >= 0) {
    *out += indent + "\tEnd Site\n" + indent + "\t{\n" + indent + "\t\tOFFSET ";
    AppendVec(out, sk.site_offsets[site], scale, DecimalsFor(scale));
    *out += "\n" + indent + "\t}\n";
  }
  *out += indent + "}\n";
}

// joint order of a depth-first write, which is the channel order in MOTION lines
std::vector<int> WriteOrder() {
  std::vector<int> order;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    for (int child = kJointCount - 1; child > j; --child) {
      if (kJointParents[child] == j) stack.push_back(child);
    }
  }
  return order;
}

// a whitespace tokenizer that knows its line
class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  bool Next(std::string_view* token) {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    *token = text_.substr(start, pos_ - start);
    return true;
  }
  int line() const { return line_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

bool ToNumber(std::string_view token, double* value) {
  const std::string s(token);
  char* end = nullptr;
  *value = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*value);
}

}  // namespace

std::string ClipToBvh(const Clip& clip, const BvhWriteOptions& options) {
  const double scale = options.units == BvhUnits::kCentimetres ? 100.0 : 1.0;
  std::string out = "HIERARCHY\n";
  WriteJoint(clip.skeleton, 0, 0, scale, &out);
  out += "MOTION\nFrames: " + std::to_string(clip.frames.size()) + "\n";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "Frame Time: %.8f\n", 1.0 / clip.fps);
  out += buffer;
  const std::vector<int> order = WriteOrder();
  std::array<Vec3, kJointCount> previous;
  previous.fill(Vec3::Zero());
  for (const ClipFrame& frame : clip.frames) {
    AppendVec(&out, frame.pose.root_translation, scale, DecimalsFor(scale));
    for (int j : order) {
      // the outer two angles are unwrapped for continuity; the middle one stays within +-90
      Vec3 e = j == 0 ? EulerYXZ(frame.pose.rotations[j]) : EulerXZY(frame.pose.rotations[j]);
      e.x() = Unwrap(e.x(), previous[j].x());
      e.z() = Unwrap(e.z(), previous[j].z());
      previous[j] = e;
      out += ' ';
      AppendVec(&out, Vec3(RadiansToDegrees(e.x()), RadiansToDegrees(e.y()), RadiansToDegrees(e.z())), 1.0);
    }
    out += '\n';
  }
  return out;
}

Expected<BvhMotion> ParseBvh(std::string_view text, const std::string& source) {
  BvhMotion motion;
  Tokens tokens(text);
  std::string_view t;
  auto fail = [&](const std::string& what) {
    return MakeError(ErrorCode::kParse, source + ":" + std::to_string(tokens.line()) + ": " + what);
  };
  auto expect = [&](std::string_view word) -> bool { return tokens.Next(&t) && t == word; };
  auto number = [&](double* v) -> bool { return tokens.Next(&t) && ToNumber(t, v); };
  if (!expect("HIERARCHY")) return fail("expected HIERARCHY at the start of the file");
  if (!tokens.Next(&t) || t != "ROOT") return fail("expected ROOT after HIERARCHY");
  std::vector<int> stack;  // open joints
  int pending_parent = -1;
  bool expect_name = true, is_end = false;
  for (;;) {
    if (expect_name) {
      BvhJoint joint;
      if (is_end) {
        if (!tokens.Next(&t) || t != "Site") return fail("expected 'Site' after 'End'");
        joint.name = motion.joints[pending_parent].name + "_end";
        joint.end_site = true;
      } else {
        if (!tokens.Next(&t)) return fail("expected a joint name");
        joint.name = std::string(t);
      }
      joint.parent = pending_parent;
      if (!expect("{")) return fail("expected '{' after " + joint.name);
      if (!expect("OFFSET")) return fail("expected OFFSET in " + joint.name);
      for (int i = 0; i < 3; ++i) {
        if (!number(&joint.offset[i])) return fail("expected 3 OFFSET numbers in " + joint.name);
      }
      if (!joint.end_site) {
        if (!expect("CHANNELS")) return fail("expected CHANNELS in " + joint.name);
        double n = 0;
        if (!number(&n) || n < 0 || n > 6 || n != std::floor(n)) return fail("expected a channel count 0..6 in " + joint.name);
        joint.first_channel = motion.channel_count;
        for (int i = 0; i < int(n); ++i) {
          if (!tokens.Next(&t)) return fail("expected a channel name");
          if (t != "Xposition" && t != "Yposition" && t != "Zposition" && t != "Xrotation" && t != "Yrotation" && t != "Zrotation") {
            return fail("unknown channel '" + std::string(t) + "' in " + joint.name);
          }
          joint.channels.emplace_back(t);
        }
        motion.channel_count += int(n);
      }
      if (motion.joints.size() >= kMaxBvhJoints) {
        return MakeError(ErrorCode::kLimit, source + ":" + std::to_string(tokens.line()) + ": " +"more than " + std::to_string(kMaxBvhJoints) + " joints and End Sites (imhap's limit)");
      }
      motion.joints.push_back(joint);
      stack.push_back(int(motion.joints.size()) - 1);
      expect_name = false;
      continue;
    }
    if (!tokens.Next(&t)) return fail("unexpected end of file inside the hierarchy");
    if (t == "JOINT" || t == "End") {
      if (motion.joints[stack.back()].end_site) return fail("an End Site cannot have children");
      pending_parent = stack.back();
      is_end = t == "End";
      expect_name = true;
    } else if (t == "}") {
      stack.pop_back();
      if (stack.empty()) break;
    } else {
      return fail("expected JOINT, End Site or '}', found '" + std::string(t) + "'");
    }
  }
  if (!expect("MOTION")) return fail("expected MOTION after the hierarchy");
  if (!expect("Frames:")) return fail("expected 'Frames:'");
  double frames = 0;
  if (!number(&frames) || frames < 0 || frames != std::floor(frames)) return fail("expected a frame count");
  if (!expect("Frame") || !expect("Time:")) return fail("expected 'Frame Time:'");
  if (!number(&motion.frame_time) || motion.frame_time <= 0) return fail("expected a positive frame time");
  // every value takes at least two bytes ("0 "): a larger count cannot be in the file
  if (frames * std::max(1, motion.channel_count) > double(text.size())) {
    return fail("Frames: " + std::to_string(std::llround(std::min(frames, 1e15))) + " is more than the file holds");
  }
  // imhap's limits: a frame count (a file without channels holds no bytes per frame) and the
  // values of all frames together
  auto limit = [&](const std::string& what) {
    return MakeError(ErrorCode::kLimit, source + ":" + std::to_string(tokens.line()) + ": " + what);
  };
  if (frames > double(kMaxBvhFrames)) {
    return limit("Frames: " + std::to_string(std::llround(frames)) + " is more than the " + std::to_string(kMaxBvhFrames) +
                " frames imhap reads");
  }
  if (frames * motion.channel_count > double(kMaxBvhValues)) {
    return limit("Frames: " + std::to_string(std::llround(frames)) + " of " + std::to_string(motion.channel_count) +
                " channels is more than the " + std::to_string(kMaxBvhValues) + " values imhap reads");
  }
  motion.frames.resize(std::size_t(frames));
  for (auto& values : motion.frames) {
    values.resize(motion.channel_count);
    for (double& v : values) {
      if (!tokens.Next(&t)) return fail("the file ends before its " + std::to_string(motion.frames.size()) + " frames");
      if (!ToNumber(t, &v)) return fail("expected a number, found '" + std::string(t) + "'");
    }
  }
  if (tokens.Next(&t)) return fail("unexpected '" + std::string(t) + "' after the last frame");
  return motion;
}

std::vector<Vec3> BvhWorldPositions(const BvhMotion& motion, int frame) {
  std::vector<Vec3> positions(motion.joints.size());
  std::vector<Quat> orientations(motion.joints.size());
  const std::vector<double>& values = motion.frames.at(frame);
  for (std::size_t i = 0; i < motion.joints.size(); ++i) {
    const BvhJoint& joint = motion.joints[i];
    Vec3 translation = joint.offset;
    Quat rotation = Quat::Identity();
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = values[joint.first_channel + c];
      const std::string& name = joint.channels[c];
      const int axis = name[0] - 'X';
      if (name.compare(1, 8, "position") == 0) {
        translation[axis] += v;
      } else {
        rotation = rotation * Quat(Eigen::AngleAxisd(DegreesToRadians(v), Vec3::Unit(axis)));
      }
    }
    if (joint.parent < 0) {
      positions[i] = translation;
      orientations[i] = rotation;
    } else {
      positions[i] = positions[joint.parent] + orientations[joint.parent] * translation;
      orientations[i] = orientations[joint.parent] * rotation;
    }
  }
  return positions;
}

}  // namespace imhap
