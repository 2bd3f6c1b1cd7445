// Pictures of a clip (`imhap render`, docs/render.md): PNG or SVG bytes drawn with Cairo.
//
// Views:
// - side: the whole motion seen from the character's right side, stick figures overlaid at the
//   keyframes (the paper's Fig. 4, 5, 7, 9): horizontal = forward along the clip's start heading,
//   vertical = up; the floor, the clip's chairs, the CoM of each figure and a metre scale bar.
// - strip: a film strip, one figure per cell, each labelled with its keyframe, frame and time.
// - top: seen from above, +X to the right and +Z down (not mirrored): the path of
//   humanoid_root, footprints where the feet are planted, the scene's obstacles and chairs (when
//   RenderOptions::scene is given), a grid in metres.
// - curves: hip, knee and ankle flexion of both legs and the trunk's forward lean (degrees) over
//   time, and the CoM's height and forward travel (metres) below; keyframe markers, an optional
//   current-frame cursor, axes with units, a legend. With RenderOptions::norms it draws instead
//   one panel per normative curve over 0-100 % of each gait cycle (or motion): the norm's band
//   (mean ± SD) and mean, the clip's curve over every cycle (the middle one bold, with its RMS
//   difference from the mean), toe-off markers and the norm's citation in the legend.
//
// Everything is in SI units inside (metres, seconds); angles are degrees in the pictures. The
// same clip and options give byte-identical output.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"
#include "imhap/scene/scene.h"
#include "imhap/view/norms.h"

namespace imhap {

enum class RenderView { kSide, kStrip, kTop, kCurves };
enum class RenderFormat { kPng, kSvg };

inline constexpr int kMinRenderSize = 64, kMaxRenderSize = 8192;             // px
inline constexpr double kMinPixelsPerMetre = 1.0, kMaxPixelsPerMetre = 10000.0;

struct RenderOptions {
  RenderView view = RenderView::kSide;
  RenderFormat format = RenderFormat::kPng;
  int width = 1600;                // px, [kMinRenderSize, kMaxRenderSize]
  int height = 900;                // px, [kMinRenderSize, kMaxRenderSize]
  // scale of the side, strip and top views; 0 fits the picture to the drawing, else
  // [kMinPixelsPerMetre, kMaxPixelsPerMetre] with the drawing centred (parts may fall outside)
  double pixels_per_metre = 0.0;
  std::string background = "#ffffff";  // "#rrggbb", or "none" (transparent; PNG and SVG)
  // the figures of the side and strip views: these frames when given, else the clip's keyframes
  // (the first and last frame when it has none); `every` > 0 adds every N-th frame (side) and
  // `count` > 0 takes N evenly spaced frames instead (strip)
  std::vector<int> frames;
  int every = 0;                   // [0, frames in the clip]
  int count = 0;                   // [0, 1000], strip only
  // the current frame: a cursor line in the curves view, the figure drawn bold in the side
  // view and its position marked in the top view
  std::optional<int> cursor_frame;
  // the scene the clip was planned in: its obstacles and chairs in the top and side views
  const Scene* scene = nullptr;
  bool labels = true;              // keyframe labels, titles, legend (false: figures only)
  // normative curves for the curves view (norms.h, LoadNormsFile): drawn as bands under the
  // clip's curves over each gait cycle; curves view only
  const Norms* norms = nullptr;
};

// "side", "strip", "top", "curves"
std::string_view RenderViewName(RenderView view);
// The view of a name; fails naming the name and the views.
Expected<RenderView> ParseRenderView(std::string_view name);
// "png", "svg"
std::string_view RenderFormatName(RenderFormat format);
// The format of an output path by its extension (.png, .svg, any case); fails naming the path.
Expected<RenderFormat> RenderFormatOf(std::string_view path);

// Checks the options against the clip; the error names the option, the value and the range.
Status CheckRenderOptions(const Clip& clip, const RenderOptions& options);

// Draws `clip` as PNG or SVG bytes (the SVG's units are pixels). Fails on bad options (as
// CheckRenderOptions), on a clip without frames, or when Cairo fails (naming its status).
Expected<std::string> RenderClip(const Clip& clip, const RenderOptions& options);

// Frees Cairo's and fontconfig's process-wide font caches (cairo_debug_reset_static_data,
// FcFini), which otherwise live until the process ends and show as leaks under LeakSanitizer.
// Call it once at the end of a program (the CLI, a test), when no other thread renders or uses
// fontconfig; rendering afterwards is allowed (the caches are built again).
void ReleaseRenderCaches();

// The flexion angles the curves view draws for one frame, in degrees: hip, knee and ankle
// (anatomical: flexion and dorsiflexion positive, AnatomicalAngleDegrees of rom.h) of the left
// and right legs, and the trunk's forward lean (the line from vl5 to skullbase against the
// vertical, in the plane of the character's own forward direction; forward positive).
struct FlexionAngles {
  double hip[2] = {0.0, 0.0};    // [0] left, [1] right
  double knee[2] = {0.0, 0.0};
  double ankle[2] = {0.0, 0.0};
  double trunk = 0.0;
};
FlexionAngles FlexionAnglesOf(const ClipFrame& frame);

}  // namespace imhap
