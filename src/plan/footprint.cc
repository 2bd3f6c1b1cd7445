#include "footprint.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

namespace imhap::plan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// direction bins of the visibility sweep (0.35 deg each)
constexpr int kBins = 1024;
constexpr double kBinsPerRadian = kBins / (2.0 * kPi);
// m: a rectangle hides what lies behind it only through its core, shrunk by this much, so that a
// hidden segment runs at least 2 um inside the rectangle (far more than the 1 nm Blocks needs)
constexpr double kShrink = 1e-6;
// rad: the directions a rectangle hides stop this short of its edges (rounding of the angles)
constexpr double kAngleSlack = 1e-9;
// bins per wedge of open directions swept beyond the first rings
constexpr int kWedgeBins = 32;
// work after which a search asks FootprintIndex::WalledIn (about 50 ms)
constexpr std::uint64_t kAskRasterAfter = 1000000;

int BinOf(const Vec2& v) {
  const int k = int(std::floor(std::atan2(v.y(), v.x()) * kBinsPerRadian));
  return ((k % kBins) + kBins) % kBins;
}

// the range of the `other` coordinate over the triangle's part whose `axis` coordinate is in
// [s0, s1]; false when that part is empty
bool SlabRange(const std::array<Vec2, 3>& tri, int axis, double s0, double s1, double* lo, double* hi) {
  const int other = 1 - axis;
  *lo = kInf, *hi = -kInf;
  auto take = [&](double v) { *lo = std::min(*lo, v), *hi = std::max(*hi, v); };
  for (const Vec2& v : tri) {
    if (v[axis] >= s0 && v[axis] <= s1) take(v[other]);
  }
  for (int e = 0; e < 3; ++e) {
    const Vec2& u = tri[e];
    const Vec2& v = tri[(e + 1) % 3];
    for (double s : {s0, s1}) {
      if ((u[axis] - s) * (v[axis] - s) < 0.0) take(u[other] + (s - u[axis]) / (v[axis] - u[axis]) * (v[other] - u[other]));
    }
  }
  return *lo <= *hi;
}

}  // namespace

// --- rectangles ----------------------------------------------------------------------------------

Rect Rect::FromBox(const Box& box, double grow, int source) {
  Rect r;
  r.center = Vec2(box.center.x(), box.center.z());
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  r.axis_x = Vec2(c, -s);  // YawRotation turns +X to (cos, -sin) and +Z to (sin, cos)
  r.axis_z = Vec2(s, c);
  r.hx = 0.5 * box.size.x() + grow;
  r.hz = 0.5 * box.size.z() + grow;
  const double ex = std::abs(c) * r.hx + std::abs(s) * r.hz, ez = std::abs(s) * r.hx + std::abs(c) * r.hz;
  r.lo = r.center - Vec2(ex, ez);
  r.hi = r.center + Vec2(ex, ez);
  r.source = source;
  return r;
}

bool Rect::Inside(const Vec2& p) const {
  const Vec2 l = Local(p);
  return std::abs(l.x()) < hx && std::abs(l.y()) < hz;
}

double Rect::Distance(const Vec2& p) const {
  const Vec2 l = Local(p);
  return Vec2(std::max(0.0, std::abs(l.x()) - hx), std::max(0.0, std::abs(l.y()) - hz)).norm();
}

Vec2 Rect::Corner(int i) const {
  const double sx = (i & 1) ? 1.0 : -1.0, sz = (i & 2) ? 1.0 : -1.0;
  return center + sx * (hx + kCornerPush) * axis_x + sz * (hz + kCornerPush) * axis_z;
}

std::pair<double, double> Rect::Clip(const Vec2& a, const Vec2& b) const {
  const Vec2 la = Local(a), d = Local(b) - la;
  double t0 = 0.0, t1 = 1.0;
  const double half[2] = {hx, hz};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (std::abs(la[k]) >= half[k]) return {1.0, 0.0};
      continue;
    }
    double e0 = (-half[k] - la[k]) / d[k], e1 = (half[k] - la[k]) / d[k];
    if (e0 > e1) std::swap(e0, e1);
    t0 = std::max(t0, e0);
    t1 = std::min(t1, e1);
    if (t0 >= t1) return {1.0, 0.0};
  }
  return {t0, t1};
}

bool Rect::Blocks(const Vec2& a, const Vec2& b) const {
  if (std::max(a.x(), b.x()) <= lo.x() || std::min(a.x(), b.x()) >= hi.x() || std::max(a.y(), b.y()) <= lo.y() ||
      std::min(a.y(), b.y()) >= hi.y()) {
    return false;
  }
  const auto [t0, t1] = Clip(a, b);
  return (t1 - t0) * (b - a).norm() > 1e-9;
}

const Rect* Blocker(const std::vector<Rect>& rects, const Vec2& a, const Vec2& b, int skip) {
  for (const Rect& r : rects) {
    if (r.source != skip && r.Blocks(a, b)) return &r;
  }
  return nullptr;
}

// --- the grid ------------------------------------------------------------------------------------

FootprintIndex::FootprintIndex(std::vector<Rect> rects, std::span<const Vec2> extra_points, FootprintTuning tuning)
    : rects_(std::move(rects)), tuning_(tuning) {
  Vec2 lo = Vec2::Constant(kInf), hi = Vec2::Constant(-kInf);
  for (const Rect& r : rects_) {
    lo = lo.cwiseMin(r.lo - Vec2::Constant(2.0 * kCornerPush));
    hi = hi.cwiseMax(r.hi + Vec2::Constant(2.0 * kCornerPush));
  }
  for (const Vec2& p : extra_points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (!(lo.x() <= hi.x() && lo.y() <= hi.y())) lo = hi = Vec2::Zero();
  lo -= Vec2::Constant(1.0);
  hi += Vec2::Constant(1.0);
  x0_ = lo.x(), z0_ = lo.y();
  const double width = hi.x() - lo.x(), depth = hi.y() - lo.y();
  // about one rectangle per cell, at most 2048 cells a side, and few cells per rectangle
  const std::size_t n = std::max<std::size_t>(1, rects_.size());
  h_ = std::max({std::sqrt(width * depth / double(n)), width / 2048.0, depth / 2048.0, 1e-3});
  for (;;) {
    nx_ = std::max(1, int(std::ceil(width / h_)));
    nz_ = std::max(1, int(std::ceil(depth / h_)));
    std::size_t registrations = 0;
    for (const Rect& r : rects_) {
      registrations += std::size_t(CellX(r.hi.x()) - CellX(r.lo.x()) + 1) * std::size_t(CellZ(r.hi.y()) - CellZ(r.lo.y()) + 1);
    }
    if (registrations <= 8 * n + 64 || (nx_ == 1 && nz_ == 1)) break;
    h_ *= 1.5;
  }
  const std::size_t cells = std::size_t(nx_) * std::size_t(nz_);
  // the rectangles of each cell (by bounding box), in order
  rect_start_.assign(cells + 1, 0);
  auto for_rect_cells = [&](const Rect& r, auto&& f) {
    for (int z = CellZ(r.lo.y()); z <= CellZ(r.hi.y()); ++z) {
      for (int x = CellX(r.lo.x()); x <= CellX(r.hi.x()); ++x) f(std::size_t(z) * nx_ + x);
    }
  };
  for (const Rect& r : rects_) for_rect_cells(r, [&](std::size_t c) { ++rect_start_[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) rect_start_[c + 1] += rect_start_[c];
  rect_ids_.resize(std::size_t(rect_start_[cells]));
  {
    std::vector<int> fill(rect_start_.begin(), rect_start_.end() - 1);
    for (std::size_t i = 0; i < rects_.size(); ++i) for_rect_cells(rects_[i], [&](std::size_t c) { rect_ids_[fill[c]++] = int(i); });
  }
  rect_stamp_.assign(rects_.size(), 0);
  cell_stamp_.assign(cells, 0);
  // the corners no rectangle contains, in the order of the rectangles and their corners
  for (std::size_t i = 0; i < rects_.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const Vec2 c = rects_[i].Corner(k);
      if (Inside(c)) continue;
      corners_.push_back(c);
      corner_rects_.push_back(int(i));
    }
  }
  corner_start_.assign(cells + 1, 0);
  auto corner_cell = [&](const Vec2& c) { return std::size_t(CellZ(c.y())) * nx_ + CellX(c.x()); };
  for (const Vec2& c : corners_) ++corner_start_[corner_cell(c) + 1];
  for (std::size_t c = 0; c < cells; ++c) corner_start_[c + 1] += corner_start_[c];
  corner_ids_.resize(corners_.size());
  std::vector<int> fill(corner_start_.begin(), corner_start_.end() - 1);
  for (std::size_t i = 0; i < corners_.size(); ++i) corner_ids_[fill[corner_cell(corners_[i])]++] = int(i);
  hidden_beyond_.assign(kBins, kInf);
}

int FootprintIndex::CellX(double x) const {
  const double f = std::floor((x - x0_) / h_);
  return f <= 0.0 ? 0 : f >= double(nx_ - 1) ? nx_ - 1 : int(f);
}

int FootprintIndex::CellZ(double z) const {
  const double f = std::floor((z - z0_) / h_);
  return f <= 0.0 ? 0 : f >= double(nz_ - 1) ? nz_ - 1 : int(f);
}

bool FootprintIndex::Inside(const Vec2& p) const {
  const std::size_t cell = std::size_t(CellZ(p.y())) * nx_ + CellX(p.x());
  for (int k = rect_start_[cell]; k < rect_start_[cell + 1]; ++k) {
    if (rects_[rect_ids_[k]].Inside(p)) return true;
  }
  return false;
}

template <class F>
bool FootprintIndex::ForCellsOnSegment(const Vec2& a, const Vec2& b, F&& f) const {
  const double min_x = std::min(a.x(), b.x()), max_x = std::max(a.x(), b.x());
  const double min_z = std::min(a.y(), b.y()), max_z = std::max(a.y(), b.y());
  const int c0 = CellX(min_x), c1 = CellX(max_x);
  const double dx = b.x() - a.x(), dz = b.y() - a.y();
  const bool steep = c0 == c1 || std::abs(dx) <= 1e-12 * (1.0 + std::abs(a.x()) + std::abs(b.x()));
  const double slope = steep ? 0.0 : dz / dx;
  // columns and rows from a's end, so that a blocked segment usually stops early
  const bool x_down = a.x() > b.x(), z_down = a.y() > b.y();
  for (int step = 0; step <= c1 - c0; ++step) {
    const int c = x_down ? c1 - step : c0 + step;
    double z_lo = min_z, z_hi = max_z;
    if (!steep) {
      // the segment's z over this column (a hair wider for rounding)
      const double slack = 1e-9 * (1.0 + std::abs(a.x()) + std::abs(b.x()));
      const double x_lo = c == c0 ? min_x : std::max(min_x, x0_ + c * h_ - slack);
      const double x_hi = c == c1 ? max_x : std::min(max_x, x0_ + (c + 1) * h_ + slack);
      const double za = a.y() + (x_lo - a.x()) * slope, zb = a.y() + (x_hi - a.x()) * slope;
      const double pad = 1e-9 * (1.0 + std::abs(za) + std::abs(zb));
      z_lo = std::max(min_z, std::min(za, zb) - pad);
      z_hi = std::min(max_z, std::max(za, zb) + pad);
    }
    const int r0 = CellZ(z_lo), r1 = CellZ(z_hi);
    for (int k = 0; k <= r1 - r0; ++k) {
      const int r = z_down ? r1 - k : r0 + k;
      if (f(std::size_t(r) * nx_ + c)) return true;
    }
  }
  return false;
}

bool FootprintIndex::Blocked(const Vec2& a, const Vec2& b) const {
  if (++stamp_ == 0) std::fill(rect_stamp_.begin(), rect_stamp_.end(), 0), std::fill(cell_stamp_.begin(), cell_stamp_.end(), 0), stamp_ = 1;
  const std::uint32_t stamp = stamp_;
  return ForCellsOnSegment(a, b, [&](std::size_t cell) {
    ++work_;
    for (int k = rect_start_[cell]; k < rect_start_[cell + 1]; ++k) {
      const int r = rect_ids_[k];
      if (rect_stamp_[r] == stamp) continue;
      rect_stamp_[r] = stamp;
      ++work_;
      if (rects_[r].Blocks(a, b)) return true;
    }
    return false;
  });
}

const Rect* FootprintIndex::FirstBlocker(const Vec2& a, const Vec2& b, int skip) const {
  if (++stamp_ == 0) std::fill(rect_stamp_.begin(), rect_stamp_.end(), 0), std::fill(cell_stamp_.begin(), cell_stamp_.end(), 0), stamp_ = 1;
  const std::uint32_t stamp = stamp_;
  int first = -1;
  ForCellsOnSegment(a, b, [&](std::size_t cell) {
    ++work_;
    for (int k = rect_start_[cell]; k < rect_start_[cell + 1]; ++k) {
      const int r = rect_ids_[k];
      if (rect_stamp_[r] == stamp) continue;
      rect_stamp_[r] = stamp;
      ++work_;
      if (rects_[r].source != skip && (first < 0 || r < first) && rects_[r].Blocks(a, b)) first = r;
    }
    return false;
  });
  return first < 0 ? nullptr : &rects_[first];
}

// --- the visibility sweep --------------------------------------------------------------------------

// Marks the directions from p in which r hides everything beyond its farthest corner: the bins
// whose whole angle lies strictly inside the angle r's core (r shrunk by kShrink) covers.
// Every segment from p along such a direction to a point beyond passes through the core, so it
// runs at least 2 kShrink inside r: r blocks it. Nothing is claimed when p is in or on r.
void FootprintIndex::Cover(const Vec2& p, const Rect& r) const {
  const Vec2 l = r.Local(p);
  if (std::abs(l.x()) < r.hx + 1e-7 && std::abs(l.y()) < r.hz + 1e-7) return;
  const double sx = r.hx - kShrink, sz = r.hz - kShrink;
  if (sx <= 0.0 || sz <= 0.0) return;
  const Vec2 to_center = r.center - p;
  const double middle = std::atan2(to_center.y(), to_center.x());
  double lo = kInf, hi = -kInf, far = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double ux = (i & 1) ? 1.0 : -1.0, uz = (i & 2) ? 1.0 : -1.0;
    const Vec2 core = r.center + ux * sx * r.axis_x + uz * sz * r.axis_z - p;
    const double angle = std::remainder(std::atan2(core.y(), core.x()) - middle, 2.0 * kPi);
    lo = std::min(lo, angle), hi = std::max(hi, angle);
    far = std::max(far, (r.center + ux * r.hx * r.axis_x + uz * r.hz * r.axis_z - p).norm());
  }
  if (hi - lo >= kPi - 1e-6) return;
  far = far * (1.0 + 1e-12) + 1e-12;
  const double u_lo = (middle + lo + kAngleSlack) * kBinsPerRadian, u_hi = (middle + hi - kAngleSlack) * kBinsPerRadian;
  const int k0 = int(std::ceil(u_lo)), k1 = int(std::floor(u_hi)) - 1;
  for (int k = k0; k <= k1; ++k) {
    double& d = hidden_beyond_[std::size_t(((k % kBins) + kBins) % kBins)];
    d = std::min(d, far);
  }
}

void FootprintIndex::VisitCell(int cell, const Vec2& p, std::vector<int>* out) const {
  if (cell_stamp_[std::size_t(cell)] == stamp_) return;
  cell_stamp_[std::size_t(cell)] = stamp_;
  ++work_;
  for (int k = rect_start_[cell]; k < rect_start_[cell + 1]; ++k) {
    const int r = rect_ids_[k];
    if (rect_stamp_[r] == stamp_) continue;
    rect_stamp_[r] = stamp_;
    Cover(p, rects_[r]);
  }
  out->insert(out->end(), corner_ids_.begin() + corner_start_[cell], corner_ids_.begin() + corner_start_[cell + 1]);
}

// Rings of cells outward from p's: the first two rings whole, then, of each ring, only the cells
// that meet a direction still open (one whose hiding distance is beyond the rings swept so far,
// so that a corner in the ring might be visible along it). Rectangles met on the way close
// directions; the sweep ends when none is open or the grid ends. Last, every corner collected
// that lies beyond the hiding distance of its direction is dropped.
void FootprintIndex::VisibleCandidates(const Vec2& p, std::vector<int>* out) const {
  if (corners_.size() < tuning_.sweep_corners) {
    for (std::size_t i = 0; i < corners_.size(); ++i) out->push_back(int(i));
    return;
  }
  if (++stamp_ == 0) std::fill(rect_stamp_.begin(), rect_stamp_.end(), 0), std::fill(cell_stamp_.begin(), cell_stamp_.end(), 0), stamp_ = 1;
  std::fill(hidden_beyond_.begin(), hidden_beyond_.end(), kInf);
  const std::size_t start = out->size();
  const int cx = CellX(p.x()), cz = CellZ(p.y());
  const int max_ring = std::max({cx, nx_ - 1 - cx, cz, nz_ - 1 - cz});
  // how far p is from everything outside the rings up to k (negative when p is off the grid)
  auto clear_to = [&](int k) {
    return std::min({p.x() - (x0_ + (cx - k) * h_), x0_ + (cx + k + 1) * h_ - p.x(), p.y() - (z0_ + (cz - k) * h_),
                     z0_ + (cz + k + 1) * h_ - p.y()});
  };
  auto visit = [&](int x, int z) {
    if (x >= 0 && x < nx_ && z >= 0 && z < nz_) VisitCell(z * nx_ + x, p, out);
  };
  // the directions still open, in order (each ring keeps those whose hiding distance lies beyond
  // the rings swept before it)
  std::vector<int>& open = open_bins_;
  open.resize(kBins);
  for (int b = 0; b < kBins; ++b) open[std::size_t(b)] = b;
  for (int k = 0; k <= max_ring; ++k) {
    if (k <= 1) {
      for (int x = cx - k; x <= cx + k; ++x) visit(x, cz - k), visit(x, cz + k);
      for (int z = cz - k + 1; z <= cz + k - 1; ++z) visit(cx - k, z), visit(cx + k, z);
      continue;
    }
    const double reached = clear_to(k - 1);
    const double bound = reached * (1.0 - 1e-9) - 1e-9;
    std::erase_if(open, [&](int b) { return hidden_beyond_[std::size_t(b)] < bound; });
    if (open.empty()) break;
    // the open runs, as wedges of at most kWedgeBins bins
    const double radius = (k + 2) * h_ * 1.5;
    auto sweep = [&](int b0, int b1) {  // bins b0 .. b1
      const double t0 = b0 / kBinsPerRadian - 1e-6, t1 = (b1 + 1) / kBinsPerRadian + 1e-6;
      const double reach = radius / std::cos(0.5 * (t1 - t0));
      const std::array<Vec2, 3> tri = {p, p + reach * Vec2(std::cos(t0), std::sin(t0)),
                                       p + reach * Vec2(std::cos(t1), std::sin(t1))};
      const double slack = 1e-9 * (1.0 + std::abs(p.x()) + std::abs(p.y()) + reach);
      double lo = 0.0, hi = 0.0;
      for (int x : {cx - k, cx + k}) {  // the ring's left and right columns
        if (x < 0 || x >= nx_) continue;
        if (!SlabRange(tri, 0, x0_ + x * h_ - slack, x0_ + (x + 1) * h_ + slack, &lo, &hi)) continue;
        const int z_lo = std::max(cz - k, CellZ(lo) - 1), z_hi = std::min(cz + k, CellZ(hi) + 1);
        for (int z = z_lo; z <= z_hi; ++z) visit(x, z);
      }
      for (int z : {cz - k, cz + k}) {  // its bottom and top rows, between those columns
        if (z < 0 || z >= nz_) continue;
        if (!SlabRange(tri, 1, z0_ + z * h_ - slack, z0_ + (z + 1) * h_ + slack, &lo, &hi)) continue;
        const int x_lo = std::max(cx - k + 1, CellX(lo) - 1), x_hi = std::min(cx + k - 1, CellX(hi) + 1);
        for (int x = x_lo; x <= x_hi; ++x) visit(x, z);
      }
    };
    // (the visits below only lower hiding distances: the list is pruned at the next ring)
    std::size_t run = 0;
    for (std::size_t i = 1; i <= open.size(); ++i) {
      if (i < open.size() && open[i] == open[i - 1] + 1 && open[i] - open[run] < kWedgeBins) continue;
      sweep(open[run], open[i - 1]);
      run = i;
    }
  }
  // drop what lies hidden
  std::size_t kept = start;
  for (std::size_t i = start; i < out->size(); ++i) {
    const Vec2 v = corners_[std::size_t((*out)[i])] - p;
    const double d = v.norm();
    if (d > 0.0 && d > hidden_beyond_[std::size_t(BinOf(v))]) continue;
    (*out)[kept++] = (*out)[i];
  }
  out->resize(kept);
}

// --- the raster of the free floor -----------------------------------------------------------------

int FootprintIndex::RasterCell(const Vec2& p) const {
  const double fx = std::floor((p.x() - rx0_) / rc_), fz = std::floor((p.y() - rz0_) / rc_);
  const int x = fx <= 0.0 ? 0 : fx >= double(rnx_ - 1) ? rnx_ - 1 : int(fx);
  const int z = fz <= 0.0 ? 0 : fz >= double(rnz_ - 1) ? rnz_ - 1 : int(fz);
  return z * rnx_ + x;
}

void FootprintIndex::MakeRaster() const {
  raster_made_ = true;
  // the grid's area (every rectangle and extra point, and a metre round them), one free cell more
  // on every side
  const double width = nx_ * h_, depth = nz_ * h_;
  rc_ = std::max(0.05, std::sqrt(width * depth / 1e6));
  rx0_ = x0_ - rc_, rz0_ = z0_ - rc_;
  rnx_ = int(std::ceil(width / rc_)) + 2, rnz_ = int(std::ceil(depth / rc_)) + 2;
  const std::size_t cells = std::size_t(rnx_) * std::size_t(rnz_);
  raster_label_.assign(cells, 0);
  // solid: the cell's four corners (so the whole cell) inside one shrunk rectangle
  for (const Rect& r : rects_) {
    const double sx = r.hx - kShrink - 1e-9, sz = r.hz - kShrink - 1e-9;
    if (sx <= 0.0 || sz <= 0.0) continue;
    const int x_lo = std::max(1, int(std::floor((r.lo.x() - rx0_) / rc_))), x_hi = std::min(rnx_ - 2, int(std::floor((r.hi.x() - rx0_) / rc_)));
    const int z_lo = std::max(1, int(std::floor((r.lo.y() - rz0_) / rc_))), z_hi = std::min(rnz_ - 2, int(std::floor((r.hi.y() - rz0_) / rc_)));
    auto inside = [&](int x, int z) {
      const Vec2 l = r.Local(Vec2(rx0_ + x * rc_, rz0_ + z * rc_));
      return std::abs(l.x()) < sx && std::abs(l.y()) < sz;
    };
    for (int z = z_lo; z <= z_hi; ++z) {
      for (int x = x_lo; x <= x_hi; ++x) {
        work_ += 1;
        int& cell = raster_label_[std::size_t(z) * rnx_ + x];
        if (cell < 0) continue;
        if (inside(x, z) && inside(x + 1, z) && inside(x, z + 1) && inside(x + 1, z + 1)) cell = -1;
      }
    }
  }
  // the free cells' 8-connected components (0 meaning not yet labelled)
  std::vector<int> stack;
  int label = 0;
  label_reaches_border_.assign(1, 0);
  for (std::size_t seed = 0; seed < cells; ++seed) {
    if (raster_label_[seed] != 0) continue;
    ++label;
    label_reaches_border_.push_back(0);
    raster_label_[seed] = label;
    stack.assign(1, int(seed));
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int x = c % rnx_, z = c / rnx_;
      if (x == 0 || z == 0 || x == rnx_ - 1 || z == rnz_ - 1) label_reaches_border_[std::size_t(label)] = 1;
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, nz = z + dz;
          if (nx < 0 || nz < 0 || nx >= rnx_ || nz >= rnz_) continue;
          int& n = raster_label_[std::size_t(nz) * rnx_ + nx];
          if (n != 0) continue;
          n = label;
          stack.push_back(nz * rnx_ + nx);
        }
      }
    }
  }
  work_ += cells;
}

std::optional<int> FootprintIndex::WalledIn(const Vec2& a, const Vec2& b) const {
  if (rects_.size() < tuning_.raster_rects) return std::nullopt;
  if (!raster_made_) MakeRaster();
  const int la = raster_label_[std::size_t(RasterCell(a))], lb = raster_label_[std::size_t(RasterCell(b))];
  if (la < 0 || lb < 0 || la == lb) return std::nullopt;
  return !label_reaches_border_[std::size_t(lb)] ? 1 : !label_reaches_border_[std::size_t(la)] ? 0 : 1;
}

// --- the search ----------------------------------------------------------------------------------

PathResult ShortestPath(const Vec2& a, const Vec2& b, const FootprintIndex& index, double max_length, std::uint64_t budget,
                        bool ask_raster) {
  PathResult result;
  const std::uint64_t work_before = index.work();
  if (!index.Blocked(a, b)) {
    result.path = std::vector<Vec2>{a, b};
    return result;
  }
  auto fail = [&](PathFailure why) {
    result.failure = why;
    result.work = index.work() - work_before;
    return result;
  };
  const std::vector<Vec2>& corners = index.corners();
  // nodes: 0 the start, 1 the goal, 2 + i corner i
  const std::size_t n = corners.size() + 2;
  auto node = [&](int i) -> const Vec2& { return i == 0 ? a : i == 1 ? b : corners[std::size_t(i - 2)]; };
  std::vector<double> cost(n, kInf);
  std::vector<int> from(n, -1);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[0] = 0.0;
  open.push({(b - a).norm(), 0});
  // the backward search: the nodes from which the goal can be reached
  std::vector<char> back(n, 0);
  std::vector<int> queue = {1};
  std::size_t head = 0;
  back[1] = 1;
  bool backward = corners.size() >= index.tuning().backward_corners;
  std::vector<int> candidates;
  bool raster_asked = !ask_raster;
  while (!open.empty()) {
    const std::uint64_t work = index.work() - work_before;
    if (work > budget) return fail(PathFailure::kBudget);
    // a search that has grown long asks the raster once whether the floor keeps a and b apart
    // (then there is no path: what the search would find after exhausting one side)
    if (!raster_asked && work > kAskRasterAfter) {
      raster_asked = true;
      if (const std::optional<int> walled = index.WalledIn(a, b)) {
        return fail(*walled == 1 ? PathFailure::kGoalEnclosed : PathFailure::kStartEnclosed);
      }
    }
    const int i = open.top().second;
    if (open.top().first > max_length) break;  // (the estimate never exceeds the true length)
    open.pop();
    if (closed[std::size_t(i)]) continue;
    closed[std::size_t(i)] = 1;
    if (i == 1) break;
    // one step backward: a node that reaches the goal, and the nodes that see it
    if (backward) {
      if (head == queue.size()) return fail(PathFailure::kGoalEnclosed);
      const int j = queue[head++];
      if (cost[std::size_t(j)] < kInf) {
        backward = false;  // the two searches met: the goal can be reached
      } else {
        candidates.clear();
        index.VisibleCandidates(node(j), &candidates);
        for (int& k : candidates) k += 2;
        candidates.push_back(0);
        for (int k : candidates) {
          if (back[std::size_t(k)] || index.Blocked(node(k), node(j))) continue;
          back[std::size_t(k)] = 1;
          if (cost[std::size_t(k)] < kInf) {
            backward = false;
            break;
          }
          queue.push_back(k);
        }
      }
    }
    candidates.clear();
    index.VisibleCandidates(node(i), &candidates);
    for (int& k : candidates) k += 2;
    candidates.push_back(1);
    for (int j : candidates) {
      if (closed[std::size_t(j)]) continue;
      const double c = cost[std::size_t(i)] + (node(j) - node(i)).norm();
      if (c >= cost[std::size_t(j)]) continue;
      if (index.Blocked(node(i), node(j))) continue;
      cost[std::size_t(j)] = c;
      from[std::size_t(j)] = i;
      open.push({c + (b - node(j)).norm(), j});
    }
  }
  if (from[1] < 0) return open.empty() ? fail(PathFailure::kStartEnclosed) : fail(PathFailure::kTooLong);
  std::vector<Vec2> path;
  for (int i = 1; i >= 0; i = from[std::size_t(i)]) path.push_back(node(i));
  std::reverse(path.begin(), path.end());
  result.path = std::move(path);
  result.work = index.work() - work_before;
  return result;
}

std::optional<std::vector<Vec2>> ShortestPathLinear(const Vec2& a, const Vec2& b, const std::vector<Rect>& rects,
                                                    double max_length) {
  if (Blocker(rects, a, b) == nullptr) return std::vector<Vec2>{a, b};
  std::vector<Vec2> nodes = {a, b};
  for (const Rect& r : rects) {
    for (int i = 0; i < 4; ++i) {
      const Vec2 c = r.Corner(i);
      if (std::none_of(rects.begin(), rects.end(), [&](const Rect& o) { return o.Inside(c); })) nodes.push_back(c);
    }
  }
  const std::size_t n = nodes.size();
  std::vector<double> cost(n, kInf);
  std::vector<int> from(n, -1);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[0] = 0.0;
  open.push({(b - a).norm(), 0});
  while (!open.empty()) {
    const int i = open.top().second;
    if (open.top().first > max_length) break;
    open.pop();
    if (closed[i]) continue;
    closed[i] = 1;
    if (i == 1) break;
    for (std::size_t j = 1; j < n; ++j) {
      if (closed[j]) continue;
      const double c = cost[i] + (nodes[j] - nodes[i]).norm();
      if (c >= cost[j]) continue;
      if (Blocker(rects, nodes[i], nodes[j]) != nullptr) continue;
      cost[j] = c;
      from[j] = i;
      open.push({c + (b - nodes[j]).norm(), int(j)});
    }
  }
  if (from[1] < 0) return std::nullopt;
  std::vector<Vec2> path;
  for (int i = 1; i >= 0; i = from[i]) path.push_back(nodes[i]);
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<int> Surrounding(const std::vector<Rect>& rects, const Vec2& p, int directions, int* open) {
  if (open != nullptr) *open = 0;
  double reach = 1.0;
  for (const Rect& r : rects) reach = std::max({reach, (r.lo - p).cwiseAbs().maxCoeff(), (r.hi - p).cwiseAbs().maxCoeff()});
  reach *= 2.0;
  std::vector<int> hit;
  for (int k = 0; k < directions; ++k) {
    const double angle = 2.0 * kPi * k / directions;
    const Vec2 end = p + reach * Vec2(std::sin(angle), std::cos(angle));
    int first = -1;
    double entry = kInf;
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const auto [t0, t1] = rects[i].Clip(p, end);
      if ((t1 - t0) * reach > 1e-9 && t0 < entry) first = int(i), entry = t0;
    }
    if (first < 0 && open != nullptr) ++*open;
    if (first >= 0 && std::find(hit.begin(), hit.end(), first) == hit.end()) hit.push_back(first);
  }
  return hit;
}

std::vector<Vec2> Simplify(const std::vector<Vec2>& path) {
  std::vector<Vec2> out;
  for (const Vec2& p : path) {
    if (!out.empty() && (p - out.back()).norm() < 1e-6) continue;
    if (out.size() >= 2) {
      const Vec2 d0 = (out.back() - out[out.size() - 2]).normalized(), d1 = (p - out.back()).normalized();
      if (d0.dot(d1) > std::cos(kTurnThreshold)) out.pop_back();
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace imhap::plan
