#include "imhap/view/render.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "imhap/core/rom.h"

namespace imhap {
namespace {

// --- colours ----------------------------------------------------------------------------------
struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};
constexpr Rgb Hex(unsigned v) { return Rgb{((v >> 16) & 255) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0}; }

// the figure: left limbs blue, right limbs red, trunk, neck and head green (all saturated, so
// that they tell apart from the grey floor, grid and text)
constexpr Rgb kLeft = Hex(0x2166ac), kRight = Hex(0xc81e2d), kCentre = Hex(0x1e8246);
constexpr Rgb kText = Hex(0x1a1a1a), kMuted = Hex(0x6b6b6b), kGrid = Hex(0xdcdcdc), kFloor = Hex(0x505050);
constexpr Rgb kChairFill = Hex(0xd9d5d0), kChairLine = Hex(0x6e6760);
constexpr Rgb kBlockFill = Hex(0xa8a8a8), kBlockLine = Hex(0x585858), kOverFill = Hex(0xe8e8ec), kOverLine = Hex(0x606070);
constexpr Rgb kPath = Hex(0xe67300), kCursor = Hex(0xd900d9);
constexpr Rgb kWhite = Hex(0xffffff), kBlack = Hex(0x000000);

Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  return Rgb{a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

struct Background {
  bool transparent = false;
  Rgb rgb = kWhite;
};

Expected<Background> ParseBackground(const std::string& text) {
  Background bg;
  if (text == "none") {
    bg.transparent = true;
    return bg;
  }
  auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
  if (text.size() == 7 && text[0] == '#' && std::all_of(text.begin() + 1, text.end(), hex)) {
    bg.rgb = Hex(unsigned(std::stoul(text.substr(1), nullptr, 16)));
    return bg;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "background '" + text + "' is not a colour (give #rrggbb, e.g. #ffffff, or none)");
}

std::string Num(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string G(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

// --- Cairo helpers ----------------------------------------------------------------------------
struct CairoDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
using CairoPtr = std::unique_ptr<cairo_t, CairoDeleter>;
using SurfacePtr = std::unique_ptr<cairo_surface_t, CairoDeleter>;

cairo_status_t AppendBytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void SetColour(cairo_t* cr, const Rgb& c, double alpha = 1.0) {
  if (alpha >= 1.0) {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
  } else {
    cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
  }
}

void Line(cairo_t* cr, const Vec2& a, const Vec2& b) {
  cairo_move_to(cr, a.x(), a.y());
  cairo_line_to(cr, b.x(), b.y());
  cairo_stroke(cr);
}

void Dashed(cairo_t* cr, double on, double off) {
  const double dashes[2] = {on, off};
  cairo_set_dash(cr, dashes, 2, 0.0);
}
void Solid(cairo_t* cr) { cairo_set_dash(cr, nullptr, 0, 0.0); }

// text with its anchor: `align` 0 left, 0.5 centre, 1 right of x; y is the baseline
double TextWidth(cairo_t* cr, const std::string& text, double size) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

void Text(cairo_t* cr, double x, double y, const std::string& text, double size, double align, const Rgb& colour) {
  const double w = TextWidth(cr, text, size);
  SetColour(cr, colour);
  cairo_move_to(cr, x - align * w, y);
  cairo_show_text(cr, text.c_str());
  cairo_new_path(cr);
}

// greedy placement of labels in rows: the first row where [x0, x1] is free
class Rows {
 public:
  explicit Rows(int max_rows) : rows_(std::size_t(max_rows)) {}
  int Place(double x0, double x1) {
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      bool free = true;
      for (const auto& [a, b] : rows_[r]) {
        if (x0 < b && a < x1) {
          free = false;
          break;
        }
      }
      if (free) {
        rows_[r].emplace_back(x0, x1);
        return int(r);
      }
    }
    return -1;
  }

 private:
  std::vector<std::vector<std::pair<double, double>>> rows_;
};

// a "nice" step (1, 2, 2.5 or 5 times a power of ten) near `raw`
double NiceStep(double raw) {
  if (!(raw > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

// the decimals that write every multiple of `step` exactly (0.25 -> 2, 0.5 -> 1, 2 -> 0)
int Decimals(double step) {
  for (int d = 0; d < 6; ++d) {
    const double scaled = step * std::pow(10.0, d);
    if (std::fabs(scaled - std::round(scaled)) < 1e-6 * std::max(1.0, scaled)) return d;
  }
  return 6;
}

// --- the figure -------------------------------------------------------------------------------
enum class Side { kLeft, kRight, kCentre };

struct Bone {
  int a, b;          // joint indices, or kSiteBase + site
  Side side;
};
constexpr int kSiteBase = 100;
constexpr int S(Site s) { return kSiteBase + Index(s); }
constexpr int J(Joint j) { return Index(j); }

// drawn far side first (the view is from the character's right: its left limbs are behind)
constexpr std::array<Bone, 25> kBones = {{
    // left leg and arm
    {J(Joint::kSacroiliac), J(Joint::kLHip), Side::kLeft},
    {J(Joint::kLHip), J(Joint::kLKnee), Side::kLeft},
    {J(Joint::kLKnee), J(Joint::kLTalocrural), Side::kLeft},
    {J(Joint::kLTalocrural), S(Site::kLHeel), Side::kLeft},
    {J(Joint::kLTalocrural), J(Joint::kLMetatarsophalangeal), Side::kLeft},
    {S(Site::kLHeel), J(Joint::kLMetatarsophalangeal), Side::kLeft},
    {J(Joint::kLMetatarsophalangeal), S(Site::kLToeTip), Side::kLeft},
    {J(Joint::kVl5), J(Joint::kLShoulder), Side::kLeft},
    {J(Joint::kLShoulder), J(Joint::kLElbow), Side::kLeft},
    {J(Joint::kLElbow), J(Joint::kLRadiocarpal), Side::kLeft},
    {J(Joint::kLRadiocarpal), S(Site::kLHandTip), Side::kLeft},
    // trunk and neck
    {J(Joint::kHumanoidRoot), J(Joint::kSacroiliac), Side::kCentre},
    {J(Joint::kHumanoidRoot), J(Joint::kVl5), Side::kCentre},
    {J(Joint::kVl5), J(Joint::kSkullbase), Side::kCentre},
    // right leg and arm
    {J(Joint::kSacroiliac), J(Joint::kRHip), Side::kRight},
    {J(Joint::kRHip), J(Joint::kRKnee), Side::kRight},
    {J(Joint::kRKnee), J(Joint::kRTalocrural), Side::kRight},
    {J(Joint::kRTalocrural), S(Site::kRHeel), Side::kRight},
    {J(Joint::kRTalocrural), J(Joint::kRMetatarsophalangeal), Side::kRight},
    {S(Site::kRHeel), J(Joint::kRMetatarsophalangeal), Side::kRight},
    {J(Joint::kRMetatarsophalangeal), S(Site::kRToeTip), Side::kRight},
    {J(Joint::kVl5), J(Joint::kRShoulder), Side::kRight},
    {J(Joint::kRShoulder), J(Joint::kRElbow), Side::kRight},
    {J(Joint::kRElbow), J(Joint::kRRadiocarpal), Side::kRight},
    {J(Joint::kRRadiocarpal), S(Site::kRHandTip), Side::kRight},
}};

Vec3 PointOf(const ClipFrame& f, int id) {
  return id >= kSiteBase ? f.model.site_positions[id - kSiteBase] : f.model.joint_positions[id];
}

Rgb SideColour(Side s) { return s == Side::kLeft ? kLeft : (s == Side::kRight ? kRight : kCentre); }

// a ground frame for the side view: u = forward along a heading from an origin, v = up
struct SideAxes {
  Vec3 origin = Vec3::Zero();
  Vec3 forward = Vec3::UnitZ();
  Vec2 Project(const Vec3& p) const { return Vec2((p - origin).dot(forward), p.y()); }
};

// the character's own forward direction in a frame, from its hips (+X is its left)
Vec3 ForwardOf(const ClipFrame& f) {
  const Vec3 lateral = f.model.joint_positions[Index(Joint::kLHip)] - f.model.joint_positions[Index(Joint::kRHip)];
  Vec3 forward(-lateral.z(), 0.0, lateral.x());
  if (forward.norm() < 1e-9) return Vec3::UnitZ();
  return forward.normalized();
}

SideAxes StartAxes(const Clip& clip) {
  SideAxes axes;
  const ClipFrame& f = clip.frames.front();
  axes.forward = ForwardOf(f);
  const Vec3 root = f.model.joint_positions[Index(Joint::kHumanoidRoot)];
  axes.origin = Vec3(root.x(), 0.0, root.z());
  return axes;
}

// the head: a circle through the skull's top, around the middle of skullbase to skull tip
struct Head {
  Vec3 centre;
  double radius;
};
Head HeadOf(const ClipFrame& f) {
  const Vec3 base = f.model.joint_positions[Index(Joint::kSkullbase)];
  const Vec3 tip = f.model.site_positions[Index(Site::kSkullTip)];
  return Head{0.5 * (base + tip), 0.5 * (tip - base).norm()};
}

// world -> pixels in a side view
struct SideMap {
  SideAxes axes;
  double scale = 100.0;      // px per metre
  Vec2 pixel = Vec2::Zero(); // pixel of (u, v) = (0, 0)
  double u_shift = 0.0;      // subtracted from u (strip cells centre each figure)
  Vec2 Px(const Vec3& p) const {
    const Vec2 uv = axes.Project(p);
    return Vec2(pixel.x() + scale * (uv.x() - u_shift), pixel.y() - scale * uv.y());
  }
  Vec2 PxUV(double u, double v) const { return Vec2(pixel.x() + scale * (u - u_shift), pixel.y() - scale * v); }
};

// the (u, v) box of a figure
struct Box2 {
  double x0 = std::numeric_limits<double>::infinity(), y0 = std::numeric_limits<double>::infinity();
  double x1 = -std::numeric_limits<double>::infinity(), y1 = -std::numeric_limits<double>::infinity();
  void Add(const Vec2& p) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  void Add(const Box2& b) {
    if (!b.empty()) {
      Add(Vec2(b.x0, b.y0));
      Add(Vec2(b.x1, b.y1));
    }
  }
  bool empty() const { return !(x0 <= x1); }
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

Box2 FigureBox(const ClipFrame& f, const SideAxes& axes) {
  Box2 box;
  for (int j = 0; j < kJointCount; ++j) box.Add(axes.Project(f.model.joint_positions[j]));
  for (int s = 0; s < kSiteCount; ++s) box.Add(axes.Project(f.model.site_positions[s]));
  const Head head = HeadOf(f);
  const Vec2 c = axes.Project(head.centre);
  box.Add(c + Vec2(head.radius, head.radius));
  box.Add(c - Vec2(head.radius, head.radius));
  return box;
}

double FigureLineWidth(double scale) { return std::clamp(0.008 * scale, 1.2, 6.0); }

// one stick figure: `strength` 1 draws the full colours, less mixes them toward the background
void DrawFigure(cairo_t* cr, const ClipFrame& f, const SideMap& map, double strength, double line_width,
                const Rgb& background) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_width(cr, line_width);
  Solid(cr);
  auto colour = [&](Side s) { return Mix(background, SideColour(s), strength); };
  auto dot = [&](int joint, Side s) {
    const Vec2 p = map.Px(f.model.joint_positions[joint]);
    SetColour(cr, colour(s));
    cairo_arc(cr, p.x(), p.y(), 0.9 * line_width, 0.0, 2.0 * kPi);
    cairo_fill(cr);
  };
  const std::array<Joint, 6> left_dots = {Joint::kLHip, Joint::kLKnee, Joint::kLTalocrural,
                                          Joint::kLShoulder, Joint::kLElbow, Joint::kLRadiocarpal};
  const std::array<Joint, 6> right_dots = {Joint::kRHip, Joint::kRKnee, Joint::kRTalocrural,
                                           Joint::kRShoulder, Joint::kRElbow, Joint::kRRadiocarpal};
  for (std::size_t i = 0; i < kBones.size(); ++i) {
    const Bone& bone = kBones[i];
    SetColour(cr, colour(bone.side));
    Line(cr, map.Px(PointOf(f, bone.a)), map.Px(PointOf(f, bone.b)));
    if (i == 10) {  // the far side done: its joints
      for (Joint j : left_dots) dot(Index(j), Side::kLeft);
    }
    if (i == 13) {  // the trunk done: the head and the trunk's joints
      const Head head = HeadOf(f);
      const Vec2 c = map.Px(head.centre);
      SetColour(cr, colour(Side::kCentre));
      cairo_new_sub_path(cr);
      cairo_arc(cr, c.x(), c.y(), std::max(0.0, head.radius * map.scale - 0.5 * line_width), 0.0, 2.0 * kPi);
      cairo_stroke(cr);
      dot(Index(Joint::kHumanoidRoot), Side::kCentre);
      dot(Index(Joint::kVl5), Side::kCentre);
    }
  }
  for (Joint j : right_dots) dot(Index(j), Side::kRight);
}

// the centre-of-mass symbol: a circle with two black quarters
void DrawCom(cairo_t* cr, const Vec2& p, double radius) {
  cairo_set_line_width(cr, std::max(1.0, 0.25 * radius));
  Solid(cr);
  SetColour(cr, kWhite);
  cairo_arc(cr, p.x(), p.y(), radius, 0.0, 2.0 * kPi);
  cairo_fill(cr);
  SetColour(cr, kBlack);
  for (double a : {0.0, kPi}) {
    cairo_move_to(cr, p.x(), p.y());
    cairo_arc(cr, p.x(), p.y(), radius, a, a + 0.5 * kPi);
    cairo_close_path(cr);
    cairo_fill(cr);
  }
  cairo_arc(cr, p.x(), p.y(), radius, 0.0, 2.0 * kPi);
  cairo_stroke(cr);
}

// --- frames and labels ------------------------------------------------------------------------
std::string KeyframeLabel(const Clip& clip, int frame) {
  std::string label;
  for (const Keyframe& k : clip.keyframes) {
    if (k.frame != frame) continue;
    if (label.find(k.name) != std::string::npos) continue;
    if (!label.empty()) label += "/";
    label += k.name;
  }
  return label;
}

std::string MotionName(const Clip& clip, int frame) {
  const int m = clip.frames[std::size_t(frame)].motion;
  return (m >= 0 && m < int(clip.motions.size())) ? clip.motions[std::size_t(m)].motion : std::string();
}

std::vector<int> FigureFrames(const Clip& clip, const RenderOptions& o, bool strip) {
  const int n = int(clip.frames.size());
  std::vector<int> frames;
  if (!o.frames.empty()) {
    frames = o.frames;
  } else if (strip && o.count > 0) {
    for (int i = 0; i < o.count; ++i) {
      frames.push_back(o.count == 1 ? 0 : int(std::lround(double(i) * (n - 1) / (o.count - 1))));
    }
  } else {
    for (const Keyframe& k : clip.keyframes) {
      if (k.frame >= 0 && k.frame < n) frames.push_back(k.frame);
    }
  }
  if (!strip && o.every > 0) {
    for (int f = 0; f < n; f += o.every) frames.push_back(f);
  }
  if (frames.empty()) {
    frames.push_back(0);
    frames.push_back(n - 1);
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::string Title(const Clip& clip, const std::string& view) {
  std::string motions;
  for (std::size_t i = 0; i < clip.motions.size(); ++i) {
    if (i == 4 && clip.motions.size() > 5) {
      motions += ", ... (" + std::to_string(clip.motions.size()) + " motions)";
      break;
    }
    motions += (i ? ", " : "") + clip.motions[i].motion;
  }
  return view + ": " + (motions.empty() ? std::string("clip") : motions) + " - " + std::to_string(clip.frames.size()) +
         " frames, " + Num(clip.duration(), 2) + " s at " + G(clip.fps) + " fps";
}

// the corners of a box's footprint (x, z), turned by its yaw
std::array<Vec3, 4> Footprint(const Box& box) {
  const Quat q = YawRotation(box.yaw);
  const double hx = 0.5 * box.size.x(), hz = 0.5 * box.size.z();
  std::array<Vec3, 4> c;
  const std::array<Vec2, 4> local = {Vec2(-hx, -hz), Vec2(hx, -hz), Vec2(hx, hz), Vec2(-hx, hz)};
  for (std::size_t i = 0; i < 4; ++i) c[i] = Vec3(box.center.x(), 0.0, box.center.z()) + q * Vec3(local[i].x(), 0.0, local[i].y());
  return c;
}

// a clip's chair as a seat box (floor to seat) in the world
Box ChairSeat(const Chair& chair) {
  Box box;
  const Vec3 dir = YawRotation(chair.facing) * Vec3::UnitZ();
  const Vec3 centre = chair.seat_front - 0.5 * chair.depth * dir;
  box.center = Vec3(centre.x(), 0.5 * chair.seat_front.y(), centre.z());
  box.size = Vec3(chair.width, chair.seat_front.y(), chair.depth);
  box.yaw = chair.facing;
  return box;
}

// the side view of a box: its u range and its vertical extent
Box2 SideBox(const Box& box, const SideAxes& axes) {
  Box2 b;
  for (const Vec3& c : Footprint(box)) {
    b.Add(Vec2(axes.Project(c).x(), box.center.y() - 0.5 * box.size.y()));
    b.Add(Vec2(axes.Project(c).x(), box.center.y() + 0.5 * box.size.y()));
  }
  return b;
}

// a chair seen from the side: the seat as a thick line, two legs, the backrest when it has one
void DrawSideChair(cairo_t* cr, const SideMap& map, const Box2& seat, double seat_height, const Box2* back) {
  const double t = std::max(2.0, 0.03 * map.scale);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  Solid(cr);
  const Vec2 a = map.PxUV(seat.x0, seat_height), b = map.PxUV(seat.x1, seat_height);
  SetColour(cr, kChairFill);
  cairo_rectangle(cr, a.x(), a.y(), b.x() - a.x(), t);
  cairo_fill_preserve(cr);
  SetColour(cr, kChairLine);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  cairo_set_line_width(cr, std::max(1.5, 0.015 * map.scale));
  const double inset = 0.02 * map.scale;
  Line(cr, Vec2(a.x() + inset, a.y() + t), Vec2(a.x() + inset, map.PxUV(0, 0).y()));
  Line(cr, Vec2(b.x() - inset, b.y() + t), Vec2(b.x() - inset, map.PxUV(0, 0).y()));
  if (back != nullptr && !back->empty() && back->h() > 0.0) {
    const Vec2 p = map.PxUV(back->x0, back->y1), q = map.PxUV(back->x1, back->y0);
    SetColour(cr, kChairFill);
    cairo_rectangle(cr, p.x(), p.y(), q.x() - p.x(), q.y() - p.y());
    cairo_fill_preserve(cr);
    SetColour(cr, kChairLine);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }
}

void DrawFloor(cairo_t* cr, double x0, double x1, double y) {
  SetColour(cr, kFloor);
  cairo_set_line_width(cr, 1.5);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  Solid(cr);
  Line(cr, Vec2(x0, y), Vec2(x1, y));
  SetColour(cr, Mix(kWhite, kFloor, 0.35));
  cairo_set_line_width(cr, 1.0);
  for (double x = x0 + 4.0; x < x1; x += 10.0) Line(cr, Vec2(x, y + 1.0), Vec2(x - 6.0, y + 7.0));
}

// a bar of a round length in metres with its label
void DrawScaleBar(cairo_t* cr, double x, double y, double scale, double max_px) {
  double metres = 1.0;
  for (double m : {10.0, 5.0, 2.0, 1.0, 0.5, 0.25, 0.1, 0.05, 0.01}) {
    metres = m;
    if (m * scale <= max_px) break;
  }
  const double w = metres * scale;
  SetColour(cr, kText);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  Solid(cr);
  Line(cr, Vec2(x, y), Vec2(x + w, y));
  Line(cr, Vec2(x, y - 5), Vec2(x, y + 5));
  Line(cr, Vec2(x + w, y - 5), Vec2(x + w, y + 5));
  Text(cr, x + w + 6.0, y + 4.0, (metres >= 1.0 ? G(metres) + " m" : G(metres * 100.0) + " cm"), 12.0, 0.0, kText);
}

// --- side view --------------------------------------------------------------------------------
void DrawSide(cairo_t* cr, const Clip& clip, const RenderOptions& o, const Rgb& bg) {
  const double W = o.width, H = o.height;
  const SideAxes axes = StartAxes(clip);
  std::vector<int> frames = FigureFrames(clip, o, false);
  if (o.cursor_frame && !std::binary_search(frames.begin(), frames.end(), *o.cursor_frame)) {
    frames.insert(std::upper_bound(frames.begin(), frames.end(), *o.cursor_frame), *o.cursor_frame);
  }
  Box2 box;
  box.Add(Vec2(0.0, 0.0));
  for (int f : frames) box.Add(FigureBox(clip.frames[std::size_t(f)], axes));
  std::vector<std::pair<Box2, Box2>> chairs;  // seat, back
  std::vector<double> seat_heights;
  for (const Chair& c : clip.chairs) {
    Box2 seat = SideBox(ChairSeat(c), axes);
    chairs.emplace_back(seat, Box2{});
    seat_heights.push_back(c.seat_front.y());
    box.Add(seat);
  }
  if (o.scene != nullptr && clip.chairs.empty()) {
    for (const SceneChair& c : o.scene->chairs) {
      chairs.emplace_back(SideBox(c.seat_box(), axes), SideBox(c.back_box(), axes));
      seat_heights.push_back(c.seat_height);
    }
  }
  // from the top: the title, the rows of labels, the drawing, the motions' names and the scale bar;
  // the labels, drawing and names together are centred in what the title leaves
  const int label_rows = o.labels ? 4 : 0;
  const double title = o.labels ? 34.0 : std::min(12.0, 0.05 * H);
  const double labels_h = 15.0 * label_rows;
  const double bottom = o.labels ? 64.0 : std::min(12.0, 0.05 * H);
  const double side_margin = o.labels ? 30.0 : std::min(12.0, 0.05 * W);
  const double avail_w = std::max(1.0, W - 2 * side_margin), avail_h = std::max(1.0, H - title - labels_h - bottom);
  const double scale = o.pixels_per_metre > 0.0
                           ? o.pixels_per_metre
                           : std::min(avail_w / std::max(box.w(), 0.1), avail_h / std::max(box.h(), 0.1));
  const double slack = H - title - labels_h - bottom - scale * box.h();
  const double drawing_top = title + labels_h + 0.5 * slack;
  SideMap map;
  map.axes = axes;
  map.scale = scale;
  map.pixel = Vec2(side_margin + 0.5 * avail_w - scale * 0.5 * (box.x0 + box.x1), drawing_top + scale * box.y1);
  const double floor_y = map.PxUV(0.0, 0.0).y();

  // the scene's obstacles behind everything, lightly
  if (o.scene != nullptr) {
    for (const Obstacle& ob : o.scene->obstacles) {
      const Box2 b = SideBox(ob.box, axes);
      const Vec2 p = map.PxUV(b.x0, b.y1), q = map.PxUV(b.x1, b.y0);
      SetColour(cr, ob.kind == ObstacleKind::kOverhead ? kOverFill : Mix(bg, kBlockFill, 0.18));
      cairo_rectangle(cr, p.x(), p.y(), q.x() - p.x(), q.y() - p.y());
      cairo_fill_preserve(cr);
      SetColour(cr, ob.kind == ObstacleKind::kOverhead ? kOverLine : kBlockLine);
      cairo_set_line_width(cr, 1.0);
      if (ob.kind == ObstacleKind::kOverhead) Dashed(cr, 5, 3);
      cairo_stroke(cr);
      Solid(cr);
    }
  }
  DrawFloor(cr, 0.0, W, floor_y);
  for (std::size_t i = 0; i < chairs.size(); ++i) {
    DrawSideChair(cr, map, chairs[i].first, seat_heights[i], &chairs[i].second);
  }

  const double lw = FigureLineWidth(scale);
  const int n = int(frames.size());
  Rows rows{label_rows};
  for (int i = 0; i < n; ++i) {
    const int f = frames[std::size_t(i)];
    const bool current = o.cursor_frame && *o.cursor_frame == f;
    const double strength = current ? 1.0 : (n == 1 ? 1.0 : 0.35 + 0.65 * double(i) / double(n - 1));
    const ClipFrame& frame = clip.frames[std::size_t(f)];
    DrawFigure(cr, frame, map, strength, current ? 1.6 * lw : lw, bg);
    DrawCom(cr, map.Px(frame.com), std::max(3.0, 1.5 * lw));
    if (!o.labels) continue;
    std::string label = KeyframeLabel(clip, f);
    if (label.empty()) label = std::to_string(f);
    const Head head = HeadOf(frame);
    const double x = map.Px(head.centre).x();
    const double w = TextWidth(cr, label, 11.0);
    const int row = rows.Place(x - 0.5 * w - 3.0, x + 0.5 * w + 3.0);
    if (row < 0) continue;
    const double y = drawing_top - 8.0 - 15.0 * row;
    Text(cr, x, y, label, 11.0, 0.5, Mix(bg, kText, std::max(strength, 0.45)));
    SetColour(cr, Mix(bg, kMuted, 0.5 * strength));
    cairo_set_line_width(cr, 0.6);
    Dashed(cr, 2, 2);
    Line(cr, Vec2(x, y + 3.0), Vec2(x, map.Px(head.centre + Vec3(0, head.radius, 0)).y() - 3.0));
    Solid(cr);
  }
  if (!o.labels) return;
  // the motions under the floor, at the forward position where each begins
  Rows motion_rows(2);
  for (const MotionRecord& m : clip.motions) {
    if (m.first_frame < 0 || m.last_frame >= int(clip.frames.size()) || m.first_frame > m.last_frame) continue;
    const double x0 = map.Px(clip.frames[std::size_t(m.first_frame)].model.joint_positions[0]).x();
    const double x1 = map.Px(clip.frames[std::size_t(m.last_frame)].model.joint_positions[0]).x();
    const double mid = 0.5 * (x0 + x1);
    const double w = TextWidth(cr, m.motion, 11.0);
    const int row = motion_rows.Place(mid - 0.5 * w - 4.0, mid + 0.5 * w + 4.0);
    if (row < 0) continue;
    Text(cr, mid, floor_y + 22.0 + 14.0 * row, m.motion, 11.0, 0.5, kMuted);
  }
  Text(cr, 12.0, 20.0, Title(clip, "side view"), 13.0, 0.0, kText);
  Text(cr, W - 12.0, 20.0, "left limbs blue, right red; CoM marked; later figures darker", 11.0, 1.0, kMuted);
  DrawScaleBar(cr, 16.0, std::min(H - 14.0, floor_y + 52.0), scale, 0.3 * W);
}

// --- strip view -------------------------------------------------------------------------------
void DrawStrip(cairo_t* cr, const Clip& clip, const RenderOptions& o, const Rgb& bg) {
  const double W = o.width, H = o.height;
  const SideAxes axes = StartAxes(clip);
  const std::vector<int> frames = FigureFrames(clip, o, true);
  const int n = int(frames.size());
  // each figure centred in its cell; one scale for all
  double fig_w = 0.2, y0 = 0.0, y1 = 0.1;
  std::vector<double> centres;
  for (int f : frames) {
    const Box2 b = FigureBox(clip.frames[std::size_t(f)], axes);
    fig_w = std::max(fig_w, b.w());
    centres.push_back(0.5 * (b.x0 + b.x1));
    y0 = std::min(y0, b.y0);
    y1 = std::max(y1, b.y1);
  }
  const double top = o.labels ? 32.0 : 6.0, margin = 6.0, label_h = o.labels ? 32.0 : 4.0, pad = 8.0;
  int best_rows = 1;
  double best_scale = 0.0;
  for (int r = 1; r <= n; ++r) {
    const int cols = (n + r - 1) / r;
    const double cw = (W - 2 * margin) / cols, ch = (H - top - margin) / r;
    const double s = std::min((cw - 2 * pad) / fig_w, (ch - label_h - 2 * pad) / (y1 - y0));
    if (s > best_scale) {
      best_scale = s;
      best_rows = r;
    }
  }
  const int rows = best_rows, cols = (n + rows - 1) / rows;
  const double cw = (W - 2 * margin) / cols, ch = (H - top - margin) / rows;
  const double scale = o.pixels_per_metre > 0.0 ? o.pixels_per_metre : std::max(best_scale, 1e-3);
  const double lw = FigureLineWidth(scale);
  for (int i = 0; i < n; ++i) {
    const int f = frames[std::size_t(i)];
    const ClipFrame& frame = clip.frames[std::size_t(f)];
    const double cx = margin + (i % cols) * cw, cy = top + (i / cols) * ch;
    cairo_save(cr);
    cairo_rectangle(cr, cx + 1, cy + 1, cw - 2, ch - 2);
    SetColour(cr, Mix(bg, kGrid, 0.6));
    cairo_set_line_width(cr, 1.0);
    Solid(cr);
    cairo_stroke_preserve(cr);
    cairo_clip(cr);
    SideMap map;
    map.axes = axes;
    map.scale = scale;
    map.u_shift = centres[std::size_t(i)];
    const double figure_bottom = cy + ch - label_h - pad;
    const double figure_top = cy + pad;
    map.pixel = Vec2(cx + 0.5 * cw, 0.5 * (figure_bottom + figure_top) + scale * 0.5 * (y0 + y1));
    const double floor_y = map.PxUV(0, 0).y();
    DrawFloor(cr, cx + 2, cx + cw - 2, floor_y);
    for (const Chair& c : clip.chairs) {
      const Box2 seat = SideBox(ChairSeat(c), axes);
      DrawSideChair(cr, map, seat, c.seat_front.y(), nullptr);
    }
    DrawFigure(cr, frame, map, 1.0, lw, bg);
    DrawCom(cr, map.Px(frame.com), std::max(3.0, 1.5 * lw));
    cairo_restore(cr);
    if (!o.labels) continue;
    std::string key = KeyframeLabel(clip, f);
    const std::string motion = MotionName(clip, f);
    std::string first = key.empty() ? motion : (motion.empty() ? key : key + " - " + motion);
    const double size = std::clamp(cw / 14.0, 8.0, 12.0);
    Text(cr, cx + 0.5 * cw, cy + ch - label_h + 12.0, first, size, 0.5, kText);
    Text(cr, cx + 0.5 * cw, cy + ch - label_h + 25.0,
         "frame " + std::to_string(f) + ", " + Num(frame.time, 2) + " s", size, 0.5, kMuted);
  }
  if (!o.labels) return;
  Text(cr, 12.0, 20.0, Title(clip, "film strip"), 13.0, 0.0, kText);
  DrawScaleBar(cr, W - 160.0, 16.0, scale, 90.0);
}

// --- top view ---------------------------------------------------------------------------------
struct TopMap {
  double scale = 100.0;
  double x0 = 0.0, z0 = 0.0;   // world (x, z) at pixel (px, py)
  double px = 0.0, py = 0.0;
  Vec2 Px(double x, double z) const { return Vec2(px + scale * (x - x0), py + scale * (z - z0)); }
  Vec2 Px(const Vec3& p) const { return Px(p.x(), p.z()); }
};

void Polygon(cairo_t* cr, const TopMap& map, const std::array<Vec3, 4>& corners) {
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Vec2 p = map.Px(corners[i]);
    if (i == 0) {
      cairo_move_to(cr, p.x(), p.y());
    } else {
      cairo_line_to(cr, p.x(), p.y());
    }
  }
  cairo_close_path(cr);
}

void DrawTopBox(cairo_t* cr, const TopMap& map, const Box& box, const Rgb& fill, const Rgb& line, bool dashed) {
  Polygon(cr, map, Footprint(box));
  SetColour(cr, fill);
  cairo_fill_preserve(cr);
  SetColour(cr, line);
  cairo_set_line_width(cr, 1.2);
  if (dashed) Dashed(cr, 6, 4);
  cairo_stroke(cr);
  Solid(cr);
}

// footprints: each stretch of frames during which a foot has its heel or toe planted, drawn at
// the first frame of the stretch with both planted (else its middle frame) from heel to toe tip
struct Footprint2 {
  Vec3 heel, toe;
  int side;
};
std::vector<Footprint2> Footprints(const Clip& clip) {
  std::vector<Footprint2> prints;
  const Site heels[2] = {Site::kLHeel, Site::kRHeel}, toes[2] = {Site::kLToeTip, Site::kRToeTip};
  const int n = int(clip.frames.size());
  for (int side = 0; side < 2; ++side) {
    int start = -1;
    for (int f = 0; f <= n; ++f) {
      const bool planted = f < n && (HasContact(clip.frames[std::size_t(f)], heels[side]) ||
                                     HasContact(clip.frames[std::size_t(f)], toes[side]));
      if (planted && start < 0) start = f;
      if (!planted && start >= 0) {
        int pick = (start + f - 1) / 2;
        for (int g = start; g < f; ++g) {
          const ClipFrame& fr = clip.frames[std::size_t(g)];
          if (HasContact(fr, heels[side]) && HasContact(fr, toes[side])) {
            pick = g;
            break;
          }
        }
        const ClipFrame& fr = clip.frames[std::size_t(pick)];
        prints.push_back(Footprint2{fr.model.site_positions[Index(heels[side])],
                                    fr.model.site_positions[Index(toes[side])], side});
        start = -1;
      }
    }
  }
  return prints;
}

void DrawTop(cairo_t* cr, const Clip& clip, const RenderOptions& o, const Rgb& bg) {
  const double W = o.width, H = o.height;
  // what must be in the picture: the path, the feet, the scene
  Box2 box;  // (x, z)
  for (const ClipFrame& f : clip.frames) {
    box.Add(Vec2(f.model.joint_positions[0].x(), f.model.joint_positions[0].z()));
    for (Site s : {Site::kLHeel, Site::kLToeTip, Site::kRHeel, Site::kRToeTip}) {
      box.Add(Vec2(f.model.site_positions[Index(s)].x(), f.model.site_positions[Index(s)].z()));
    }
  }
  std::vector<Box> clip_chairs;
  for (const Chair& c : clip.chairs) clip_chairs.push_back(ChairSeat(c));
  auto add_box = [&](const Box& b) {
    for (const Vec3& c : Footprint(b)) box.Add(Vec2(c.x(), c.z()));
  };
  if (o.scene != nullptr) {
    for (const Obstacle& ob : o.scene->obstacles) add_box(ob.box);
    for (const SceneChair& c : o.scene->chairs) add_box(c.seat_box());
  } else {
    for (const Box& b : clip_chairs) add_box(b);
  }
  const double top = o.labels ? 44.0 : 10.0, margin = o.labels ? 40.0 : 10.0;
  const double avail_w = std::max(1.0, W - 2 * margin), avail_h = std::max(1.0, H - top - margin);
  const double scale = o.pixels_per_metre > 0.0
                           ? o.pixels_per_metre
                           : std::min(avail_w / std::max(box.w(), 0.2), avail_h / std::max(box.h(), 0.2));
  TopMap map;
  map.scale = scale;
  map.x0 = 0.5 * (box.x0 + box.x1);
  map.z0 = 0.5 * (box.y0 + box.y1);
  map.px = margin + 0.5 * avail_w;
  map.py = top + 0.5 * avail_h;

  // the grid in metres, labelled along the top and left edges
  const double step = NiceStep(48.0 / scale);
  const double wx0 = map.x0 - map.px / scale, wx1 = map.x0 + (W - map.px) / scale;
  const double wz0 = map.z0 - map.py / scale, wz1 = map.z0 + (H - map.py) / scale;
  cairo_set_line_width(cr, 1.0);
  Solid(cr);
  for (double x = std::ceil(wx0 / step) * step; x <= wx1; x += step) {
    const double px = map.Px(x, 0.0).x();
    SetColour(cr, std::fabs(x) < 1e-9 ? Mix(kGrid, kFloor, 0.3) : kGrid);
    Line(cr, Vec2(px, top - 6.0), Vec2(px, H));
    if (o.labels) Text(cr, px, top - 10.0, Num(x, Decimals(step)), 10.0, 0.5, kMuted);
  }
  for (double z = std::ceil(wz0 / step) * step; z <= wz1; z += step) {
    const double py = map.Px(0.0, z).y();
    if (py < top + 6.0) continue;
    SetColour(cr, std::fabs(z) < 1e-9 ? Mix(kGrid, kFloor, 0.3) : kGrid);
    Line(cr, Vec2(0.0, py), Vec2(W, py));
    if (o.labels) Text(cr, 4.0, py - 3.0, Num(z, Decimals(step)), 10.0, 0.0, kMuted);
  }

  // the scene
  if (o.scene != nullptr) {
    for (const Obstacle& ob : o.scene->obstacles) {
      if (ob.kind == ObstacleKind::kBlocking) DrawTopBox(cr, map, ob.box, kBlockFill, kBlockLine, false);
    }
    for (const SceneChair& c : o.scene->chairs) {
      DrawTopBox(cr, map, c.seat_box(), kChairFill, kChairLine, false);
      if (c.back_height > 0.0) DrawTopBox(cr, map, c.back_box(), kChairLine, kChairLine, false);
    }
  } else {
    for (const Box& b : clip_chairs) DrawTopBox(cr, map, b, kChairFill, kChairLine, false);
  }

  // the footprints
  const double breadth = clip.skeleton.foot_breadth > 0.0 ? clip.skeleton.foot_breadth : 0.09;
  for (const Footprint2& p : Footprints(clip)) {
    const Vec2 a = map.Px(p.heel), b = map.Px(p.toe);
    const Vec2 d = b - a;
    const double len = d.norm();
    if (len < 1e-6) continue;
    const Vec2 side = Vec2(-d.y(), d.x()) / len * (0.5 * breadth * scale);
    const Rgb c = p.side == 0 ? kLeft : kRight;
    cairo_move_to(cr, a.x() + 0.7 * side.x(), a.y() + 0.7 * side.y());
    cairo_line_to(cr, b.x() + side.x(), b.y() + side.y());
    cairo_line_to(cr, b.x() - side.x(), b.y() - side.y());
    cairo_line_to(cr, a.x() - 0.7 * side.x(), a.y() - 0.7 * side.y());
    cairo_close_path(cr);
    SetColour(cr, Mix(bg, c, 0.3));
    cairo_fill_preserve(cr);
    SetColour(cr, c);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
  }

  // overhead obstacles above the feet: outlines, dashed
  if (o.scene != nullptr) {
    for (const Obstacle& ob : o.scene->obstacles) {
      if (ob.kind == ObstacleKind::kOverhead) {
        Polygon(cr, map, Footprint(ob.box));
        SetColour(cr, kOverLine, 0.12);
        cairo_fill_preserve(cr);
        SetColour(cr, kOverLine);
        cairo_set_line_width(cr, 1.5);
        Dashed(cr, 7, 4);
        cairo_stroke(cr);
        Solid(cr);
      }
    }
  }

  // the path of humanoid_root
  SetColour(cr, kPath);
  cairo_set_line_width(cr, std::clamp(0.02 * scale, 2.0, 4.0));
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const Vec2 p = map.Px(clip.frames[i].model.joint_positions[0]);
    if (i == 0) {
      cairo_move_to(cr, p.x(), p.y());
    } else {
      cairo_line_to(cr, p.x(), p.y());
    }
  }
  if (clip.frames.size() == 1) {
    const Vec2 p = map.Px(clip.frames[0].model.joint_positions[0]);
    cairo_line_to(cr, p.x(), p.y());
  }
  cairo_stroke(cr);
  // start (a ring) and end (an arrowhead the way it faces)
  {
    const Vec2 s = map.Px(clip.frames.front().model.joint_positions[0]);
    SetColour(cr, kText);
    cairo_set_line_width(cr, 1.5);
    cairo_arc(cr, s.x(), s.y(), 6.0, 0.0, 2.0 * kPi);
    cairo_stroke(cr);
    const ClipFrame& last = clip.frames.back();
    const Vec2 e = map.Px(last.model.joint_positions[0]);
    const Vec3 f3 = ForwardOf(last);
    const Vec2 f(f3.x(), f3.z()), l(-f3.z(), f3.x());
    const Vec2 tip = e + 14.0 * f, b1 = e + 5.0 * l, b2 = e - 5.0 * l;
    cairo_move_to(cr, tip.x(), tip.y());
    cairo_line_to(cr, b1.x(), b1.y());
    cairo_line_to(cr, b2.x(), b2.y());
    cairo_close_path(cr);
    cairo_fill(cr);
  }
  if (o.cursor_frame) {
    const Vec2 c = map.Px(clip.frames[std::size_t(*o.cursor_frame)].model.joint_positions[0]);
    SetColour(cr, kCursor);
    cairo_set_line_width(cr, 2.0);
    cairo_arc(cr, c.x(), c.y(), 8.0, 0.0, 2.0 * kPi);
    cairo_stroke(cr);
  }
  if (!o.labels) return;
  // names: the obstacles and chairs, and the motions along the path
  if (o.scene != nullptr) {
    for (const Obstacle& ob : o.scene->obstacles) {
      const Vec2 c = map.Px(ob.box.center);
      std::string name = ob.name;
      if (ob.kind == ObstacleKind::kOverhead) name += " (underside " + Num(ob.underside(), 2) + " m)";
      Text(cr, c.x(), c.y() + 4.0, name, 10.0, 0.5, ob.kind == ObstacleKind::kOverhead ? kOverLine : kText);
    }
    for (const SceneChair& c : o.scene->chairs) {
      const Vec2 p = map.Px(c.position.x(), c.position.y());
      Text(cr, p.x(), p.y() + 4.0, c.name, 10.0, 0.5, kChairLine);
    }
  }
  std::vector<Box2> placed;
  for (const MotionRecord& m : clip.motions) {
    if (m.first_frame < 0 || m.last_frame >= int(clip.frames.size()) || m.first_frame > m.last_frame) continue;
    const Vec2 p = map.Px(clip.frames[std::size_t((m.first_frame + m.last_frame) / 2)].model.joint_positions[0]);
    const double w = TextWidth(cr, m.motion, 10.0);
    Box2 r;
    r.Add(Vec2(p.x() + 10.0, p.y() - 12.0));
    r.Add(Vec2(p.x() + 14.0 + w, p.y() + 2.0));
    bool overlaps = false;
    for (const Box2& q : placed) overlaps = overlaps || (r.x0 < q.x1 && q.x0 < r.x1 && r.y0 < q.y1 && q.y0 < r.y1);
    if (overlaps) continue;
    placed.push_back(r);
    Text(cr, p.x() + 12.0, p.y() - 2.0, m.motion, 10.0, 0.0, kPath);
  }
  Text(cr, 12.0, 18.0, Title(clip, "top view"), 13.0, 0.0, kText);
  Text(cr, W - 12.0, 18.0, "x (m) to the right, z (m) down; path of humanoid_root, footprints left blue, right red",
       11.0, 1.0, kMuted);
  DrawScaleBar(cr, W - 150.0, H - 14.0, scale, 100.0);
}

// --- curves view ------------------------------------------------------------------------------
struct Series {
  std::string name;
  Rgb colour;
  bool dashed;
  std::vector<double> values;
};

struct Panel {
  double x0, y0, x1, y1;   // pixels
  double t0, t1, v0, v1;   // data
  double X(double t) const { return x0 + (x1 - x0) * (t - t0) / (t1 - t0); }
  double Y(double v) const { return y1 - (y1 - y0) * (v - v0) / (v1 - v0); }
};

void DataRange(const std::vector<Series>& series, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -std::numeric_limits<double>::infinity();
  for (const Series& s : series) {
    for (double v : s.values) {
      *lo = std::min(*lo, v);
      *hi = std::max(*hi, v);
    }
  }
  if (!(*lo <= *hi)) {
    *lo = 0.0;
    *hi = 1.0;
  }
  if (*hi - *lo < 1e-6) {
    *lo -= 0.5;
    *hi += 0.5;
  }
}

void DrawPanel(cairo_t* cr, const Panel& p, const std::vector<Series>& series, const std::vector<double>& times,
               const std::string& unit, bool labels) {
  SetColour(cr, kWhite);
  cairo_rectangle(cr, p.x0, p.y0, p.x1 - p.x0, p.y1 - p.y0);
  cairo_fill(cr);
  // value ticks and grid
  const double vstep = NiceStep((p.v1 - p.v0) / 6.0);
  cairo_set_line_width(cr, 1.0);
  Solid(cr);
  for (double v = std::ceil(p.v0 / vstep) * vstep; v <= p.v1 + 1e-9; v += vstep) {
    const double y = p.Y(v);
    SetColour(cr, kGrid);
    Line(cr, Vec2(p.x0, y), Vec2(p.x1, y));
    SetColour(cr, kText);
    Line(cr, Vec2(p.x0 - 4.0, y), Vec2(p.x0, y));
    if (labels) Text(cr, p.x0 - 7.0, y + 4.0, Num(std::fabs(v) < 1e-12 ? 0.0 : v, Decimals(vstep)), 10.0, 1.0, kText);
  }
  const double tstep = NiceStep((p.t1 - p.t0) / 10.0);
  for (double t = std::ceil(p.t0 / tstep) * tstep; t <= p.t1 + 1e-9; t += tstep) {
    const double x = p.X(t);
    SetColour(cr, Mix(kWhite, kGrid, 0.6));
    Line(cr, Vec2(x, p.y0), Vec2(x, p.y1));
    SetColour(cr, kText);
    Line(cr, Vec2(x, p.y1), Vec2(x, p.y1 + 4.0));
    if (labels) Text(cr, x, p.y1 + 15.0, Num(t, Decimals(tstep)), 10.0, 0.5, kText);
  }
  if (labels) {
    cairo_save(cr);
    cairo_move_to(cr, p.x0 - 44.0, 0.5 * (p.y0 + p.y1));
    cairo_rotate(cr, -0.5 * kPi);
    const double w = TextWidth(cr, unit, 11.0);
    cairo_rel_move_to(cr, -0.5 * w, 0.0);
    SetColour(cr, kText);
    cairo_show_text(cr, unit.c_str());
    cairo_new_path(cr);
    cairo_restore(cr);
  }
  // the curves, clipped to the panel
  cairo_save(cr);
  cairo_rectangle(cr, p.x0, p.y0, p.x1 - p.x0, p.y1 - p.y0);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  cairo_set_line_width(cr, 1.8);
  for (const Series& s : series) {
    if (s.dashed) {
      Dashed(cr, 6, 3);
    } else {
      Solid(cr);
    }
    SetColour(cr, s.colour);
    for (std::size_t i = 0; i < s.values.size(); ++i) {
      const double x = p.X(times[i]), y = p.Y(s.values[i]);
      if (i == 0) {
        cairo_move_to(cr, x, y);
      } else {
        cairo_line_to(cr, x, y);
      }
    }
    cairo_stroke(cr);
  }
  Solid(cr);
  cairo_restore(cr);
  SetColour(cr, kText);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, p.x0, p.y0, p.x1 - p.x0, p.y1 - p.y0);
  cairo_stroke(cr);
}

void DrawLegend(cairo_t* cr, double x, double y, const std::vector<Series>& series) {
  for (const Series& s : series) {
    SetColour(cr, s.colour);
    cairo_set_line_width(cr, 2.0);
    if (s.dashed) {
      Dashed(cr, 6, 3);
    } else {
      Solid(cr);
    }
    Line(cr, Vec2(x, y - 4.0), Vec2(x + 26.0, y - 4.0));
    Solid(cr);
    Text(cr, x + 32.0, y, s.name, 11.0, 0.0, kText);
    y += 16.0;
  }
}

// --- curves against normative bands ----------------------------------------------------------
constexpr Rgb kBand = Hex(0xd5dbe3), kBandMean = Hex(0x4a5568);

// `text` broken at spaces into lines no wider than `width` pixels at `size`
std::vector<std::string> Wrap(cairo_t* cr, const std::string& text, double size, double width) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(at, end - at);
    at = end + 1;
    if (word.empty()) continue;
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && TextWidth(cr, longer, size) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void Polyline(cairo_t* cr, const Panel& p, const std::vector<double>& xs, const std::vector<double>& ys) {
  for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
    if (i == 0) {
      cairo_move_to(cr, p.X(xs[i]), p.Y(ys[i]));
    } else {
      cairo_line_to(cr, p.X(xs[i]), p.Y(ys[i]));
    }
  }
}

void DrawNormCurves(cairo_t* cr, const Clip& clip, const RenderOptions& o) {
  const Norms& norms = *o.norms;
  const double W = o.width, H = o.height;
  const std::vector<double>& pct = norms.percent;
  const std::size_t k = norms.curves.size();
  const double legend_w = o.labels ? 270.0 : 10.0;
  const double left = o.labels ? 70.0 : 10.0, top = o.labels ? 40.0 : 10.0, bottom = o.labels ? 44.0 : 10.0;
  const double gap = o.labels ? 26.0 : 8.0;
  const double panel_h = std::max(20.0, (H - top - bottom - gap * double(k - 1)) / double(k));
  const double x1 = std::max(left + 10.0, W - legend_w);
  int steady_first = 0, steady_last = 0;
  std::size_t cycle_count = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const NormCurve& curve = norms.curves[c];
    const int side = curve.side;
    const Rgb colour = side == 0 ? kLeft : kRight;
    const std::vector<GaitCycle> stretches = NormStretches(clip, norms.cycle, side);
    const std::size_t steady = stretches.size() / 2;
    std::vector<std::vector<double>> values;
    for (const GaitCycle& g : stretches) values.push_back(CycleCurve(clip, g, curve.quantity, side, pct));
    steady_first = stretches[steady].first_frame;
    steady_last = stretches[steady].last_frame;
    cycle_count = stretches.size();
    // the value range: band and curves
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < pct.size(); ++i) {
      lo = std::min(lo, curve.mean[i] - curve.sd[i]);
      hi = std::max(hi, curve.mean[i] + curve.sd[i]);
    }
    for (const auto& v : values) {
      for (double x : v) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
    if (hi - lo < 1e-6) {
      lo -= 0.5;
      hi += 0.5;
    }
    const double pad = 0.06 * (hi - lo);
    const double y0 = top + double(c) * (panel_h + gap);
    Panel p{left, y0, x1, y0 + panel_h, pct.front(), pct.back(), lo - pad, hi + pad};
    DrawPanel(cr, p, {}, {}, "deg", o.labels);
    cairo_save(cr);
    cairo_rectangle(cr, p.x0, p.y0, p.x1 - p.x0, p.y1 - p.y0);
    cairo_clip(cr);
    // the band
    SetColour(cr, kBand);
    for (std::size_t i = 0; i < pct.size(); ++i) {
      const double x = p.X(pct[i]), y = p.Y(curve.mean[i] + curve.sd[i]);
      if (i == 0) {
        cairo_move_to(cr, x, y);
      } else {
        cairo_line_to(cr, x, y);
      }
    }
    for (std::size_t i = pct.size(); i-- > 0;) cairo_line_to(cr, p.X(pct[i]), p.Y(curve.mean[i] - curve.sd[i]));
    cairo_close_path(cr);
    cairo_fill(cr);
    // its mean
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    SetColour(cr, kBandMean);
    cairo_set_line_width(cr, 1.4);
    Dashed(cr, 7, 4);
    Polyline(cr, p, pct, curve.mean);
    cairo_stroke(cr);
    Solid(cr);
    // toe off: the norm's (grey) and the steady cycle's (the side's colour)
    auto toe_off = [&](double percent, const Rgb& c2) {
      SetColour(cr, c2);
      cairo_set_line_width(cr, 1.0);
      Dashed(cr, 2, 3);
      Line(cr, Vec2(p.X(percent), p.y0), Vec2(p.X(percent), p.y1));
      Solid(cr);
      if (o.labels) Text(cr, p.X(percent) + 3.0, p.y1 - 5.0, "TO", 9.0, 0.0, c2);
    };
    if (norms.toe_off_percent >= 0.0) toe_off(norms.toe_off_percent, kBandMean);
    const GaitCycle& sc = stretches[steady];
    if (sc.toe_off_frame >= 0 && sc.last_frame > sc.first_frame) {
      const double ta = clip.frames[std::size_t(sc.first_frame)].time, tb = clip.frames[std::size_t(sc.last_frame)].time;
      if (tb > ta) toe_off(100.0 * (clip.frames[std::size_t(sc.toe_off_frame)].time - ta) / (tb - ta), colour);
    }
    // the clip's cycles, the steady one last and bold
    for (std::size_t s = 0; s < values.size(); ++s) {
      if (s == steady) continue;
      SetColour(cr, colour, 0.35);
      cairo_set_line_width(cr, 1.0);
      Polyline(cr, p, pct, values[s]);
      cairo_stroke(cr);
    }
    SetColour(cr, colour);
    cairo_set_line_width(cr, 2.4);
    Polyline(cr, p, pct, values[steady]);
    cairo_stroke(cr);
    cairo_restore(cr);
    if (o.labels) {
      const std::string name = curve.label + (curve.quantity == GaitQuantity::kTrunkLean ? "" : side == 0 ? " (left)" : " (right)");
      Text(cr, p.x0 + 8.0, p.y0 + 16.0, name, 12.0, 0.0, kText);
      const std::string rms = "RMS " + Num(RmsDifference(values[steady], curve.mean), 1) + " deg from the mean";
      Text(cr, p.x1 - 8.0, p.y0 + 16.0, rms, 11.0, 1.0, colour);
    }
  }
  if (!o.labels) return;
  Text(cr, 12.0, 18.0, Title(clip, "curves") + " against " + (norms.name.empty() ? std::string("norms") : norms.name), 13.0,
       0.0, kText);
  const std::string axis = norms.cycle == NormCycle::kMotion ? "% of each motion" : "% of the gait cycle (heel strike to heel strike)";
  Text(cr, 0.5 * (left + x1), H - 10.0, axis, 11.0, 0.5, kText);
  // the legend: what is drawn, then the source
  double lx = x1 + 14.0, ly = top + 12.0;
  const double text_x = lx + 32.0;
  SetColour(cr, kBand);
  cairo_rectangle(cr, lx, ly - 10.0, 26.0, 12.0);
  cairo_fill(cr);
  Text(cr, text_x, ly, "norm: mean ± band", 11.0, 0.0, kText);
  ly += 16.0;
  SetColour(cr, kBandMean);
  cairo_set_line_width(cr, 1.4);
  Dashed(cr, 7, 4);
  Line(cr, Vec2(lx, ly - 4.0), Vec2(lx + 26.0, ly - 4.0));
  Solid(cr);
  Text(cr, text_x, ly, "norm: mean", 11.0, 0.0, kText);
  ly += 16.0;
  const Rgb colour = norms.curves.front().side == 0 ? kLeft : kRight;
  SetColour(cr, colour);
  cairo_set_line_width(cr, 2.4);
  Line(cr, Vec2(lx, ly - 4.0), Vec2(lx + 26.0, ly - 4.0));
  std::string steady_name = "middle cycle";
  if (norms.cycle == NormCycle::kMotion) {
    steady_name = "middle motion";
  } else if (GaitCycles(clip, norms.curves.front().side).empty()) {
    steady_name = "whole clip as one cycle";
  }
  Text(cr, text_x, ly, steady_name + ", frames " + std::to_string(steady_first) + "-" + std::to_string(steady_last), 11.0,
       0.0, kText);
  ly += 16.0;
  if (cycle_count > 1) {
    SetColour(cr, colour, 0.35);
    cairo_set_line_width(cr, 1.0);
    Line(cr, Vec2(lx, ly - 4.0), Vec2(lx + 26.0, ly - 4.0));
    Text(cr, text_x, ly, "the other " + std::to_string(cycle_count - 1) + (cycle_count > 2 ? " cycles" : " cycle"), 11.0,
         0.0, kText);
    ly += 16.0;
  }
  ly += 8.0;
  for (const std::string& line : Wrap(cr, "Norm: " + norms.citation, 10.0, W - lx - 8.0)) {
    Text(cr, lx, ly, line, 10.0, 0.0, kText);
    ly += 13.0;
  }
  if (!norms.band.empty()) {
    ly += 4.0;
    for (const std::string& line : Wrap(cr, "Band: " + norms.band, 10.0, W - lx - 8.0)) {
      Text(cr, lx, ly, line, 10.0, 0.0, kMuted);
      ly += 13.0;
    }
  }
}

void DrawCurves(cairo_t* cr, const Clip& clip, const RenderOptions& o, const Rgb& bg) {
  (void)bg;
  if (o.norms) {
    DrawNormCurves(cr, clip, o);
    return;
  }
  const double W = o.width, H = o.height;
  const std::size_t n = clip.frames.size();
  std::vector<double> times(n);
  for (std::size_t i = 0; i < n; ++i) times[i] = clip.frames[i].time;
  const Rgb hip = Hex(0x1f77b4), knee = Hex(0x2ca02c), ankle = Hex(0x9467bd), trunk = Hex(0x8c564b);
  std::vector<Series> angles = {{"hip flexion L", hip, false, {}},   {"hip flexion R", hip, true, {}},
                                {"knee flexion L", knee, false, {}}, {"knee flexion R", knee, true, {}},
                                {"ankle dorsiflexion L", ankle, false, {}}, {"ankle dorsiflexion R", ankle, true, {}},
                                {"trunk lean", trunk, false, {}}};
  std::vector<Series> com = {{"CoM height", Hex(0xd62728), false, {}}, {"CoM forward", Hex(0x17becf), false, {}}};
  for (Series& s : angles) s.values.reserve(n);
  const SideAxes axes = StartAxes(clip);
  for (const ClipFrame& f : clip.frames) {
    const FlexionAngles a = FlexionAnglesOf(f);
    for (int side = 0; side < 2; ++side) {
      angles[std::size_t(0 + side)].values.push_back(a.hip[side]);
      angles[std::size_t(2 + side)].values.push_back(a.knee[side]);
      angles[std::size_t(4 + side)].values.push_back(a.ankle[side]);
    }
    angles[6].values.push_back(a.trunk);
    com[0].values.push_back(f.com.y());
    com[1].values.push_back(axes.Project(f.com).x());
  }
  const double legend_w = o.labels ? 200.0 : 10.0;
  const double left = o.labels ? 70.0 : 10.0, top = o.labels ? 52.0 : 10.0, bottom = o.labels ? 40.0 : 10.0;
  const double gap = o.labels ? 40.0 : 10.0;
  const double plot_h = std::max(20.0, H - top - bottom - gap);
  const double t1 = n > 1 ? times.back() : 1.0 / clip.fps;
  Panel upper{left, top, std::max(left + 10.0, W - legend_w), top + 0.62 * plot_h, 0.0, t1, 0.0, 1.0};
  Panel lower{left, upper.y1 + gap, upper.x1, upper.y1 + gap + 0.38 * plot_h, 0.0, t1, 0.0, 1.0};
  double lo = 0.0, hi = 0.0;
  DataRange(angles, &lo, &hi);
  const double pad_a = 0.06 * (hi - lo);
  upper.v0 = lo - pad_a;
  upper.v1 = hi + pad_a;
  DataRange(com, &lo, &hi);
  const double pad_c = 0.08 * (hi - lo);
  lower.v0 = std::min(0.0, lo - pad_c);
  lower.v1 = hi + pad_c;

  // the motions as bands behind both panels
  if (clip.motions.size() > 1) {
    for (std::size_t m = 0; m < clip.motions.size(); ++m) {
      const MotionRecord& r = clip.motions[m];
      if (r.first_frame < 0 || r.last_frame >= int(n) || r.first_frame > r.last_frame) continue;
      const double xa = upper.X(times[std::size_t(r.first_frame)]), xb = upper.X(times[std::size_t(r.last_frame)]);
      SetColour(cr, m % 2 ? Hex(0xf4f4f4) : Hex(0xffffff));
      cairo_rectangle(cr, xa, upper.y0, xb - xa, lower.y1 - upper.y0);
      cairo_fill(cr);
    }
  }
  DrawPanel(cr, upper, angles, times, "angle (deg)", o.labels);
  DrawPanel(cr, lower, com, times, "position (m)", o.labels);
  if (clip.motions.size() > 1 && o.labels) {
    Rows motion_rows(1);
    for (const MotionRecord& r : clip.motions) {
      if (r.first_frame < 0 || r.last_frame >= int(n) || r.first_frame > r.last_frame) continue;
      const double xa = upper.X(times[std::size_t(r.first_frame)]), xb = upper.X(times[std::size_t(r.last_frame)]);
      const double w = TextWidth(cr, r.motion, 10.0);
      if (xb - xa < w + 4.0 || motion_rows.Place(xa, xb) < 0) continue;
      Text(cr, 0.5 * (xa + xb), lower.y0 - 6.0, r.motion, 10.0, 0.5, kMuted);
      SetColour(cr, kMuted);
      cairo_set_line_width(cr, 1.0);
      Line(cr, Vec2(xa + 1.0, lower.y0 - 3.0), Vec2(xb - 1.0, lower.y0 - 3.0));
    }
  }
  // keyframe markers
  Rows key_rows(2);
  for (const Keyframe& k : clip.keyframes) {
    if (k.frame < 0 || k.frame >= int(n)) continue;
    const double x = upper.X(times[std::size_t(k.frame)]);
    SetColour(cr, kMuted);
    cairo_set_line_width(cr, 0.8);
    Dashed(cr, 3, 3);
    Line(cr, Vec2(x, upper.y0), Vec2(x, upper.y1));
    Line(cr, Vec2(x, lower.y0), Vec2(x, lower.y1));
    Solid(cr);
    if (!o.labels) continue;
    const double w = TextWidth(cr, k.name, 9.0);
    const int row = key_rows.Place(x - 0.5 * w - 2.0, x + 0.5 * w + 2.0);
    if (row >= 0) Text(cr, x, upper.y0 - 5.0 - 11.0 * row, k.name, 9.0, 0.5, kMuted);
  }
  // the current frame
  if (o.cursor_frame) {
    const int f = *o.cursor_frame;
    const double x = upper.X(times[std::size_t(f)]);
    SetColour(cr, kCursor);
    cairo_set_line_width(cr, 2.0);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    Line(cr, Vec2(x, upper.y0), Vec2(x, lower.y1));
    if (o.labels) {
      const std::string label = "frame " + std::to_string(f) + ", " + Num(times[std::size_t(f)], 2) + " s";
      const double w = TextWidth(cr, label, 10.0);
      const double tx = std::clamp(x + 4.0, upper.x0 + 2.0, upper.x1 - w - 2.0);
      Text(cr, tx, lower.y0 - 20.0, label, 10.0, 0.0, kCursor);
    }
  }
  if (!o.labels) return;
  Text(cr, 12.0, 18.0, Title(clip, "curves"), 13.0, 0.0, kText);
  Text(cr, 0.5 * (upper.x0 + upper.x1), H - 8.0, "time (s)", 11.0, 0.5, kText);
  DrawLegend(cr, upper.x1 + 14.0, upper.y0 + 12.0, angles);
  DrawLegend(cr, upper.x1 + 14.0, lower.y0 + 12.0, com);
}

// Cairo names an SVG's surfaces after a process-wide counter ("surface6" in the second render of
// a process): renumber them in order of first appearance so that the same drawing gives the same
// bytes whatever was rendered before.
std::string RenumberSurfaces(const std::string& svg) {
  static constexpr std::string_view kWord = "surface";
  std::vector<std::string> seen;
  std::string out;
  out.reserve(svg.size());
  std::size_t i = 0;
  while (i < svg.size()) {
    const std::size_t at = svg.find(kWord, i);
    if (at == std::string::npos) {
      out.append(svg, i, std::string::npos);
      break;
    }
    std::size_t end = at + kWord.size();
    while (end < svg.size() && std::isdigit(static_cast<unsigned char>(svg[end]))) ++end;
    out.append(svg, i, at - i);
    if (end == at + kWord.size()) {
      out.append(kWord);
    } else {
      const std::string id = svg.substr(at, end - at);
      auto it = std::find(seen.begin(), seen.end(), id);
      if (it == seen.end()) it = seen.insert(seen.end(), id);
      out.append(kWord);
      out.append(std::to_string(1 + (it - seen.begin())));
    }
    i = end;
  }
  return out;
}

Status CairoError(cairo_status_t status, const std::string& what) {
  return MakeError(ErrorCode::kIo, "render: " + what + ": " + cairo_status_to_string(status));
}

}  // namespace

std::string_view RenderViewName(RenderView view) {
  switch (view) {
    case RenderView::kSide: return "side";
    case RenderView::kStrip: return "strip";
    case RenderView::kTop: return "top";
    case RenderView::kCurves: return "curves";
  }
  return "side";
}

Expected<RenderView> ParseRenderView(std::string_view name) {
  for (RenderView v : {RenderView::kSide, RenderView::kStrip, RenderView::kTop, RenderView::kCurves}) {
    if (name == RenderViewName(v)) return v;
  }
  return MakeError(ErrorCode::kNotFound, "view '" + std::string(name) + "' is unknown (side, strip, top, curves)");
}

std::string_view RenderFormatName(RenderFormat format) { return format == RenderFormat::kSvg ? "svg" : "png"; }

Expected<RenderFormat> RenderFormatOf(std::string_view path) {
  const std::size_t dot = path.rfind('.');
  const std::size_t slash = path.find_last_of("/\\");
  if (dot != std::string_view::npos && (slash == std::string_view::npos || dot > slash)) {
    std::string ext(path.substr(dot + 1));
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == "png") return RenderFormat::kPng;
    if (ext == "svg") return RenderFormat::kSvg;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "output '" + std::string(path) + "': a picture is .png or .svg (the extension sets the format)");
}

Status CheckRenderOptions(const Clip& clip, const RenderOptions& o) {
  const int n = int(clip.frames.size());
  if (n == 0) return MakeError(ErrorCode::kInvalidArgument, "clip: no frames to render");
  auto size = [](const char* name, int v) -> Status {
    if (v < kMinRenderSize || v > kMaxRenderSize) {
      return MakeError(ErrorCode::kOutOfRange, std::string(name) + " " + std::to_string(v) + " px is out of range [" +
                                                   std::to_string(kMinRenderSize) + ", " +
                                                   std::to_string(kMaxRenderSize) + "]");
    }
    return Status::Ok();
  };
  if (Status s = size("width", o.width); !s) return s;
  if (Status s = size("height", o.height); !s) return s;
  const double ppm = o.pixels_per_metre;
  if (!(ppm == 0.0 || (ppm >= kMinPixelsPerMetre && ppm <= kMaxPixelsPerMetre))) {
    return MakeError(ErrorCode::kOutOfRange, "pixels_per_metre " + G(ppm) + " is out of range: 0 (fit) or [" +
                                                 G(kMinPixelsPerMetre) + ", " + G(kMaxPixelsPerMetre) + "]");
  }
  if (auto bg = ParseBackground(o.background); !bg) return bg.error();
  const std::string frame_range = "[0, " + std::to_string(n - 1) + "] (the clip's frames)";
  for (std::size_t i = 0; i < o.frames.size(); ++i) {
    if (o.frames[i] < 0 || o.frames[i] >= n) {
      return MakeError(ErrorCode::kOutOfRange, "frames[" + std::to_string(i) + "] " + std::to_string(o.frames[i]) +
                                                   " is out of range " + frame_range);
    }
  }
  if (o.every < 0 || o.every > n) {
    return MakeError(ErrorCode::kOutOfRange, "every " + std::to_string(o.every) + " is out of range [0, " +
                                                 std::to_string(n) + "] (0: keyframes only)");
  }
  if (o.count < 0 || o.count > 1000) {
    return MakeError(ErrorCode::kOutOfRange,
                     "count " + std::to_string(o.count) + " is out of range [0, 1000] (0: the keyframes)");
  }
  if (o.cursor_frame && (*o.cursor_frame < 0 || *o.cursor_frame >= n)) {
    return MakeError(ErrorCode::kOutOfRange,
                     "cursor_frame " + std::to_string(*o.cursor_frame) + " is out of range " + frame_range);
  }
  if (o.norms && o.view != RenderView::kCurves) {
    return MakeError(ErrorCode::kInvalidArgument, "norms: only the curves view draws normative bands (the view is " +
                                                      std::string(RenderViewName(o.view)) + ")");
  }
  if (o.norms && (o.norms->curves.empty() || o.norms->percent.size() < 2)) {
    return MakeError(ErrorCode::kInvalidArgument, "norms: no curves to draw");
  }
  return Status::Ok();
}

Expected<std::string> RenderClip(const Clip& clip, const RenderOptions& o) {
  if (Status s = CheckRenderOptions(clip, o); !s) return s.error();
  const Background bg = *ParseBackground(o.background);
  std::string bytes;
  SurfacePtr surface;
  if (o.format == RenderFormat::kPng) {
    surface.reset(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, o.width, o.height));
  } else {
    surface.reset(cairo_svg_surface_create_for_stream(AppendBytes, &bytes, o.width, o.height));
    if (cairo_surface_status(surface.get()) == CAIRO_STATUS_SUCCESS) {
      cairo_svg_surface_restrict_to_version(surface.get(), CAIRO_SVG_VERSION_1_1);
      cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
    }
  }
  if (cairo_status_t st = cairo_surface_status(surface.get()); st != CAIRO_STATUS_SUCCESS) {
    return CairoError(st, "creating the surface").error();
  }
  {
    CairoPtr cr(cairo_create(surface.get()));
    if (!bg.transparent) {
      SetColour(cr.get(), bg.rgb);
      cairo_paint(cr.get());
    }
    cairo_select_font_face(cr.get(), "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    switch (o.view) {
      case RenderView::kSide: DrawSide(cr.get(), clip, o, bg.rgb); break;
      case RenderView::kStrip: DrawStrip(cr.get(), clip, o, bg.rgb); break;
      case RenderView::kTop: DrawTop(cr.get(), clip, o, bg.rgb); break;
      case RenderView::kCurves: DrawCurves(cr.get(), clip, o, bg.rgb); break;
    }
    if (cairo_status_t st = cairo_status(cr.get()); st != CAIRO_STATUS_SUCCESS) {
      return CairoError(st, "drawing").error();
    }
  }
  if (o.format == RenderFormat::kPng) {
    cairo_surface_flush(surface.get());
    if (cairo_status_t st = cairo_surface_write_to_png_stream(surface.get(), AppendBytes, &bytes);
        st != CAIRO_STATUS_SUCCESS) {
      return CairoError(st, "writing the PNG").error();
    }
  } else {
    cairo_surface_finish(surface.get());
    if (cairo_status_t st = cairo_surface_status(surface.get()); st != CAIRO_STATUS_SUCCESS) {
      return CairoError(st, "writing the SVG").error();
    }
    surface.reset();
    return RenumberSurfaces(bytes);
  }
  return bytes;
}

void ReleaseRenderCaches() {
  cairo_debug_reset_static_data();
  // fontconfig comes with Cairo; imhap_view links only Cairo, so its FcFini is looked up in the
  // process rather than linked
  using FcFiniFunction = void (*)();
  if (void* fini = dlsym(RTLD_DEFAULT, "FcFini")) reinterpret_cast<FcFiniFunction>(fini)();
}

FlexionAngles FlexionAnglesOf(const ClipFrame& frame) {
  FlexionAngles a;
  const Joint hips[2] = {Joint::kLHip, Joint::kRHip}, knees[2] = {Joint::kLKnee, Joint::kRKnee};
  const Joint ankles[2] = {Joint::kLTalocrural, Joint::kRTalocrural};
  for (int s = 0; s < 2; ++s) {
    a.hip[s] = AnatomicalAngleDegrees(hips[s], frame.pose.rotations[Index(hips[s])]);
    a.knee[s] = AnatomicalAngleDegrees(knees[s], frame.pose.rotations[Index(knees[s])]);
    a.ankle[s] = AnatomicalAngleDegrees(ankles[s], frame.pose.rotations[Index(ankles[s])]);
  }
  const Vec3 d = frame.model.joint_positions[Index(Joint::kSkullbase)] - frame.model.joint_positions[Index(Joint::kVl5)];
  a.trunk = RadiansToDegrees(std::atan2(d.dot(ForwardOf(frame)), d.y()));
  return a;
}

}  // namespace imhap
