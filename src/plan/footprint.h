// The planner's 2D part (docs/planner.md "Path search"): footprints on the floor as oriented
// rectangles, a uniform grid over them (the spatial index), the visibility graph over their
// corners searched with A*, and the path's simplification. Ground points are (x, z) in metres.
//
// The search is the exact A* the planner always ran (the same nodes in the same order, the same
// edge test, the same pops), made fast by three things that do not change its result:
// - every segment and point test asks only the rectangles the grid has near it;
// - the edges out of a node are looked for only among the corners that may be visible from it:
//   an angular sweep outward from the node, ring of grid cells by ring, marks the directions the
//   nearer rectangles already hide, and the sweep goes on only along the directions still open;
// - a walled-in goal is found at once: a search backward from the goal runs beside the A* (one
//   node each per step) and, when it runs out of nodes without meeting the start's side, proves
//   that no route exists, so the A* does not have to exhaust everything outside the wall; and a
//   search that grows long asks a raster of the free floor whether start and goal lie in
//   different components of it (a large walled-in part, or a start walled in with the goal).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "imhap/core/types.h"
#include "imhap/scene/scene.h"

namespace imhap::plan {

// smaller heading changes are not turned (Simplify drops them)
inline constexpr double kTurnThreshold = DegreesToRadians(0.01);
// m, the corners of grown footprints (the graph's nodes) lie this far outside them
inline constexpr double kCornerPush = 1e-3;

// A box's footprint grown by `grow` on every side: an oriented rectangle in (x, z).
struct Rect {
  Vec2 center = Vec2::Zero();
  Vec2 axis_x = Vec2(1, 0), axis_z = Vec2(0, 1);  // the box's own x and z axes on the floor
  double hx = 0.0, hz = 0.0;                      // half extents
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();      // bounding box
  int source = -1;                                // index into the planner's list of things

  static Rect FromBox(const Box& box, double grow, int source);
  Vec2 Local(const Vec2& p) const {
    const Vec2 d = p - center;
    return Vec2(d.dot(axis_x), d.dot(axis_z));
  }
  // p strictly inside
  bool Inside(const Vec2& p) const;
  // distance from p to the rectangle (0 inside)
  double Distance(const Vec2& p) const;
  // corner i (0-3) pushed kCornerPush outward along both axes
  Vec2 Corner(int i) const;
  // the part [t0, t1] of the segment a + t (b - a), t in [0, 1], inside the open rectangle;
  // empty (t0 >= t1) when it does not enter it
  std::pair<double, double> Clip(const Vec2& a, const Vec2& b) const;
  // a -> b runs more than 1 nm inside the rectangle
  bool Blocks(const Vec2& a, const Vec2& b) const;
};

// The first rectangle (in order) that blocks a -> b, skipping those of source `skip`; nullptr
// when none does. Linear: for the few tests outside the search.
const Rect* Blocker(const std::vector<Rect>& rects, const Vec2& a, const Vec2& b, int skip = -1);

// From what size on FootprintIndex's shortcuts pay (below, doing without them is quicker; the
// results are the same either way). Tests set them to 0 to put every shortcut to work on small
// layouts.
struct FootprintTuning {
  std::size_t sweep_corners = 256;      // fewer corners: every corner is a candidate
  std::size_t backward_corners = 1024;  // fewer corners: no backward search beside the A*
  std::size_t raster_rects = 256;       // fewer rectangles: WalledIn is never conclusive
};

// A uniform grid of square cells over the rectangles' bounding boxes, and the visibility graph's
// corner nodes (every rectangle corner, Rect::Corner, that no rectangle contains), in the order of
// the rectangles and their corners. Built once per set of rectangles; its queries give exactly
// the answers of the linear tests. Not thread-safe (queries use scratch space).
class FootprintIndex {
 public:
  // `extra_points` are places the queries will start from (start, waypoints, goal): the grid
  // covers them too
  explicit FootprintIndex(std::vector<Rect> rects, std::span<const Vec2> extra_points = {}, FootprintTuning tuning = {});
  const FootprintTuning& tuning() const { return tuning_; }

  const std::vector<Rect>& rects() const { return rects_; }
  const std::vector<Vec2>& corners() const { return corners_; }
  // the rectangle (index into rects()) of each corner
  const std::vector<int>& corner_rects() const { return corner_rects_; }
  double cell_size() const { return h_; }
  int columns() const { return nx_; }
  int rows() const { return nz_; }

  // some rectangle contains p (Rect::Inside)
  bool Inside(const Vec2& p) const;
  // some rectangle blocks a -> b (Rect::Blocks)
  bool Blocked(const Vec2& a, const Vec2& b) const;
  // the first rectangle in order that blocks a -> b with a source other than `skip`, as Blocker
  const Rect* FirstBlocker(const Vec2& a, const Vec2& b, int skip = -1) const;
  // Appends the indices (into corners()) of every corner q that p may see: every q with
  // !Blocked(p, q) is among them (and some hidden ones may be too).
  void VisibleCandidates(const Vec2& p, std::vector<int>* out) const;

  // Which of a and b is walled in when the free floor proves them apart, else nullopt: on a
  // raster of the floor (cells of 5 cm or more, at most about a million), a cell is solid when it
  // lies wholly inside one rectangle shrunk by kShrink; every path the search could find runs
  // through 8-connected free cells, so a and b in different components of the free cells have
  // no path between them. Inconclusive (nullopt) when they share a component, when either lies
  // in a solid cell, and for fewer than FootprintTuning::raster_rects rectangles (the search alone is quick
  // there). The raster is made at the first call. Returns 0 for a, 1 for b: the one whose
  // component does not reach the raster's border (b when neither does).
  std::optional<int> WalledIn(const Vec2& a, const Vec2& b) const;

  // work done so far: rectangle tests and cells passed in Blocked and FirstBlocker, cells swept
  // and rasterized
  std::uint64_t work() const { return work_; }

 private:
  int CellX(double x) const;
  int CellZ(double z) const;
  // calls f(cell) for every cell the segment a -> b may pass through, from a's end on, until f
  // returns true; returns whether it did
  template <class F>
  bool ForCellsOnSegment(const Vec2& a, const Vec2& b, F&& f) const;
  void Cover(const Vec2& p, const Rect& r) const;
  void VisitCell(int cell, const Vec2& p, std::vector<int>* out) const;

  std::vector<Rect> rects_;
  FootprintTuning tuning_;
  std::vector<Vec2> corners_;
  std::vector<int> corner_rects_;
  double x0_ = 0.0, z0_ = 0.0, h_ = 1.0;
  int nx_ = 1, nz_ = 1;
  std::vector<int> rect_start_, rect_ids_;      // per cell (CSR): the rectangles whose box meets it
  std::vector<int> corner_start_, corner_ids_;  // per cell (CSR): the corners in it

  // the raster (WalledIn)
  void MakeRaster() const;
  int RasterCell(const Vec2& p) const;
  mutable bool raster_made_ = false;
  mutable double rx0_ = 0.0, rz0_ = 0.0, rc_ = 1.0;
  mutable int rnx_ = 0, rnz_ = 0;
  mutable std::vector<int> raster_label_;        // per cell: -1 solid, else its free component
  mutable std::vector<char> label_reaches_border_;

  // scratch
  mutable std::vector<std::uint32_t> rect_stamp_, cell_stamp_;
  mutable std::uint32_t stamp_ = 0;
  mutable std::vector<double> hidden_beyond_;  // per direction bin: every point farther is hidden
  mutable std::vector<int> open_bins_;         // the sweep's open directions
  mutable std::uint64_t work_ = 0;
};

// Why ShortestPath found no path.
enum class PathFailure {
  kNone,
  kTooLong,       // every path is longer than max_length
  kStartEnclosed, // nothing outside the start's enclosure: the search ran out of nodes
  kGoalEnclosed,  // the backward search from the goal ran out of nodes without meeting the start's
  kBudget,        // the search did more than `budget` units of work
};

struct PathResult {
  std::optional<std::vector<Vec2>> path;
  PathFailure failure = PathFailure::kNone;
  std::uint64_t work = 0;  // FootprintIndex::work the search did
};

// The shortest polyline a -> b outside every rectangle of `index`: a straight line when nothing
// blocks it, else A* over the visibility graph of the start, the goal and the index's corners.
// No path (nullopt) when there is none no longer than `max_length`, or when the search would do
// more than `budget` units of work (FootprintIndex::work). A search that grows long asks
// FootprintIndex::WalledIn once, unless `ask_raster` is false (for tests: the search alone).
PathResult ShortestPath(const Vec2& a, const Vec2& b, const FootprintIndex& index,
                        double max_length = std::numeric_limits<double>::infinity(),
                        std::uint64_t budget = std::numeric_limits<std::uint64_t>::max(), bool ask_raster = true);

// The reference search (the planner's before the index): every node against every other, every
// segment against every rectangle. For tests: ShortestPath must give exactly its path.
std::optional<std::vector<Vec2>> ShortestPathLinear(const Vec2& a, const Vec2& b, const std::vector<Rect>& rects,
                                                    double max_length = std::numeric_limits<double>::infinity());

// The rectangles (indices into `rects`, unique, by direction) that rays from p in `directions`
// directions around it enter first: what a walled-in place is walled in by. Linear.
// `open`, when given, receives how many of the rays enter none.
std::vector<int> Surrounding(const std::vector<Rect>& rects, const Vec2& p, int directions = 64, int* open = nullptr);

// Drops repeated points and points where the path goes straight on (turns under 0.01 deg).
std::vector<Vec2> Simplify(const std::vector<Vec2>& path);

}  // namespace imhap::plan
