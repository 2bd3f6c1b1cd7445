// The planner's 2D part on its own: the grid's queries against the linear ones, the visibility
// sweep's candidates against every visible corner, and the fast search against the reference
// search (the planner's before the index) on random, touching, aligned and walled-in layouts.
#include "plan/footprint.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace imhap::plan {
namespace {

struct Layout {
  std::vector<Rect> rects;
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();  // where the test's points are drawn
};

double Uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53); }

Box MakeBox(const Vec2& c, double sx, double sz, double yaw) {
  Box b;
  b.center = Vec3(c.x(), 0.5, c.y());
  b.size = Vec3(sx, 1.0, sz);
  b.yaw = yaw;
  return b;
}

// random turned boxes in a square, grown by 0.3 m
Layout RandomLayout(std::uint64_t seed, int count, double side) {
  std::mt19937_64 rng(seed);
  Layout l;
  for (int i = 0; i < count; ++i) {
    const Vec2 c(Uniform(rng, 0.0, side), Uniform(rng, 0.0, side));
    l.rects.push_back(Rect::FromBox(MakeBox(c, Uniform(rng, 0.1, 1.5), Uniform(rng, 0.1, 1.5), Uniform(rng, -kPi, kPi)), 0.3, i));
  }
  l.lo = Vec2(-1.0, -1.0), l.hi = Vec2(side + 1.0, side + 1.0);
  return l;
}

// axis-aligned boxes on a grid, some touching edge to edge (the grown halves add up to the
// spacing exactly), some corner to corner, with collinear corners everywhere
Layout AlignedLayout(std::uint64_t seed, int columns) {
  std::mt19937_64 rng(seed);
  Layout l;
  int source = 0;
  for (int i = 0; i < columns; ++i) {
    for (int j = 0; j < columns; ++j) {
      if (rng() % 3 == 0) continue;
      const double size = rng() % 2 == 0 ? 0.4 : 0.2;  // grown by 0.3: 1.0 m (touching) or 0.8 m
      l.rects.push_back(Rect::FromBox(MakeBox(Vec2(i * 1.0, j * 1.0), size, size, 0.0), 0.3, source++));
    }
  }
  l.lo = Vec2(-1.5, -1.5), l.hi = Vec2(columns + 0.5, columns + 0.5);
  return l;
}

// a ring of overlapping boxes around (0, 0) inside a field of random ones
Layout WalledLayout(std::uint64_t seed) {
  Layout l = RandomLayout(seed, 40, 16.0);
  for (Rect& r : l.rects) r.center += Vec2(-8.0, -8.0), r.lo += Vec2(-8.0, -8.0), r.hi += Vec2(-8.0, -8.0);
  int source = int(l.rects.size());
  std::vector<Rect> ring;
  for (int k = 0; k < 24; ++k) {
    const double a = 2.0 * kPi * k / 24;
    ring.push_back(Rect::FromBox(MakeBox(Vec2(3.0 * std::cos(a), 3.0 * std::sin(a)), 0.5, 0.5, a), 0.3, source++));
  }
  // (the field's boxes inside or on the ring dropped)
  std::erase_if(l.rects, [](const Rect& r) { return r.center.norm() < 4.0; });
  l.rects.insert(l.rects.end(), ring.begin(), ring.end());
  l.lo = Vec2(-9.0, -9.0), l.hi = Vec2(9.0, 9.0);
  return l;
}

Vec2 Draw(std::mt19937_64& rng, const Layout& l) { return Vec2(Uniform(rng, l.lo.x(), l.hi.x()), Uniform(rng, l.lo.y(), l.hi.y())); }

void ExpectSamePath(const std::optional<std::vector<Vec2>>& fast, const std::optional<std::vector<Vec2>>& reference,
                    const std::string& what) {
  ASSERT_EQ(fast.has_value(), reference.has_value()) << what;
  if (!fast) return;
  ASSERT_EQ(fast->size(), reference->size()) << what;
  for (std::size_t i = 0; i < fast->size(); ++i) {
    // bit for bit: the same nodes in the same order
    EXPECT_EQ((*fast)[i].x(), (*reference)[i].x()) << what << " point " << i;
    EXPECT_EQ((*fast)[i].y(), (*reference)[i].y()) << what << " point " << i;
  }
}

// every shortcut on, whatever the size
constexpr FootprintTuning kEverything{0, 0, 0};

std::vector<Layout> Layouts() {
  return {RandomLayout(1, 30, 10.0), RandomLayout(2, 80, 12.0), RandomLayout(3, 150, 10.0), AlignedLayout(4, 9),
          AlignedLayout(5, 12), WalledLayout(6), WalledLayout(7)};
}

TEST(FootprintIndex, QueriesMatchTheLinearOnes) {
  std::mt19937_64 rng(11);
  for (const Layout& l : Layouts()) {
    const FootprintIndex index(l.rects, {}, kEverything);
    int blocked = 0;
    for (int q = 0; q < 3000; ++q) {
      const Vec2 a = Draw(rng, l);
      // segments of every length, and some from a corner, along an axis or through corners
      Vec2 b = Draw(rng, l);
      if (q % 4 == 1) b = a + (b - a) * 0.1;
      if (q % 4 == 2 && !index.corners().empty()) b = index.corners()[rng() % index.corners().size()];
      if (q % 8 == 3) b = Vec2(a.x(), b.y());
      const Rect* first = Blocker(l.rects, a, b);
      EXPECT_EQ(index.Blocked(a, b), first != nullptr);
      // (the index holds its own copy: compare places in the list)
      auto in_index = [&](const Rect* r) { return r == nullptr ? -1 : int(r - index.rects().data()); };
      auto in_list = [&](const Rect* r) { return r == nullptr ? -1 : int(r - l.rects.data()); };
      EXPECT_EQ(in_index(index.FirstBlocker(a, b)), in_list(first));
      const int skip = first != nullptr ? first->source : -1;
      EXPECT_EQ(in_index(index.FirstBlocker(a, b, skip)), in_list(Blocker(l.rects, a, b, skip)));
      EXPECT_EQ(index.Inside(a), std::any_of(l.rects.begin(), l.rects.end(), [&](const Rect& r) { return r.Inside(a); }));
      blocked += first != nullptr;
    }
    EXPECT_GT(blocked, 300);  // (the layouts are not empty)
    EXPECT_LT(blocked, 3000);
    // the corners: every corner no rectangle contains, in order
    std::vector<Vec2> corners;
    for (const Rect& r : l.rects) {
      for (int k = 0; k < 4; ++k) {
        const Vec2 c = r.Corner(k);
        if (std::none_of(l.rects.begin(), l.rects.end(), [&](const Rect& o) { return o.Inside(c); })) corners.push_back(c);
      }
    }
    ASSERT_EQ(index.corners().size(), corners.size());
    for (std::size_t i = 0; i < corners.size(); ++i) EXPECT_EQ(index.corners()[i], corners[i]);
  }
}

TEST(FootprintIndex, CandidatesHoldEveryVisibleCorner) {
  std::mt19937_64 rng(12);
  for (const Layout& l : Layouts()) {
    const FootprintIndex index(l.rects, {}, kEverything);
    std::size_t visible = 0, candidates = 0;
    for (int q = 0; q < 60; ++q) {
      // from corners (the search's nodes) and from anywhere
      const Vec2 p = q % 2 == 0 ? index.corners()[rng() % index.corners().size()] : Draw(rng, l);
      std::vector<int> found;
      index.VisibleCandidates(p, &found);
      const std::set<int> set(found.begin(), found.end());
      for (std::size_t i = 0; i < index.corners().size(); ++i) {
        if (Blocker(l.rects, p, index.corners()[i]) != nullptr) continue;
        ++visible;
        EXPECT_TRUE(set.count(int(i))) << "corner " << i << " is visible from (" << p.x() << ", " << p.y() << ")";
      }
      candidates += found.size();
    }
    EXPECT_GT(visible, 0u);
    EXPECT_GE(candidates, visible);
  }
}

TEST(FootprintIndex, CandidatesAreFewInADenseField) {
  // the sweep stops where nearer boxes hide everything: far fewer candidates than corners
  const Layout l = RandomLayout(13, 1500, 40.0);
  const FootprintIndex index(l.rects, {}, kEverything);
  std::vector<int> found;
  for (int k = 0; k < 20; ++k) index.VisibleCandidates(index.corners()[std::size_t(k) * 97], &found);
  EXPECT_LT(found.size() / 20, index.corners().size() / 10) << found.size() / 20 << " of " << index.corners().size();
}

TEST(ShortestPath, SameAsTheReferenceSearch) {
  std::mt19937_64 rng(21);
  int paths = 0, none = 0;
  for (const Layout& l : Layouts()) {
    // every shortcut, and the planner's defaults
    const FootprintIndex index(l.rects, {}, kEverything), planners(l.rects);
    for (int q = 0; q < 12; ++q) {
      const Vec2 a = Draw(rng, l), b = q % 3 == 0 ? Vec2(0.0, 0.0) : Draw(rng, l);
      // no limit, a generous one and a tight one
      for (double max_length : {std::numeric_limits<double>::infinity(), 2.0 * (b - a).norm() + 1.0, 1.05 * (b - a).norm()}) {
        const PathResult fast = ShortestPath(a, b, index, max_length);
        ExpectSamePath(ShortestPath(a, b, planners, max_length).path, fast.path, "defaults");
        const auto reference = ShortestPathLinear(a, b, l.rects, max_length);
        ExpectSamePath(fast.path, reference, "layout with " + std::to_string(l.rects.size()) + " rects, query " + std::to_string(q));
        paths += fast.path.has_value();
        none += !fast.path.has_value();
      }
    }
  }
  EXPECT_GT(paths, 50);
  EXPECT_GT(none, 10);
}

TEST(ShortestPath, AWalledInGoalOrStartIsFoundAtOnce) {
  const Layout l = WalledLayout(8);
  const FootprintIndex index(l.rects, {}, kEverything);
  const Vec2 outside(-8.5, -8.5), inside(0.0, 0.0);
  const PathResult goal = ShortestPath(outside, inside, index);
  EXPECT_FALSE(goal.path.has_value());
  EXPECT_EQ(goal.failure, PathFailure::kGoalEnclosed);
  const PathResult start = ShortestPath(inside, outside, index);
  EXPECT_FALSE(start.path.has_value());
  EXPECT_EQ(start.failure, PathFailure::kStartEnclosed);
  // both within the ring: a path
  const PathResult within = ShortestPath(Vec2(-1.5, 0.0), Vec2(1.5, 0.2), index);
  ASSERT_TRUE(within.path.has_value());
  EXPECT_EQ(within.failure, PathFailure::kNone);
  // the backward search proves it without exhausting the outside: little work next to the
  // reference search's every node against every node
  EXPECT_LT(goal.work, index.corners().size() * 40);
  // what walls it in: the ring's boxes (sources 40 and up), seen from the middle
  const std::vector<int> around = Surrounding(l.rects, inside);
  EXPECT_GE(around.size(), 12u);
  for (int r : around) EXPECT_GE(l.rects[std::size_t(r)].source, 40);
}

TEST(ShortestPath, NoPathWithinTheLimit) {
  const Layout l = RandomLayout(10, 80, 12.0);
  const FootprintIndex index(l.rects, {}, kEverything);
  std::mt19937_64 rng(10);
  int tried = 0;
  for (int q = 0; q < 200 && tried < 5; ++q) {
    const Vec2 a = Draw(rng, l), b = Draw(rng, l);
    if (!index.Blocked(a, b) || index.Inside(a) || index.Inside(b)) continue;
    const PathResult free = ShortestPath(a, b, index);
    if (!free.path) continue;
    ++tried;
    // (a blocked straight line: every path is longer than it)
    const PathResult limited = ShortestPath(a, b, index, (b - a).norm());
    EXPECT_FALSE(limited.path.has_value());
    EXPECT_EQ(limited.failure, PathFailure::kTooLong);
  }
  EXPECT_EQ(tried, 5);
}

// a large walled-in part: a square of 0.5 m boxes 0.4 m apart round 12 m x 12 m, a field of
// boxes inside and outside it
Layout LargeEnclosure(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Layout l;
  int source = 0;
  for (double t = -6.0; t <= 6.0; t += 0.4) {
    for (const Vec2& c : {Vec2(t, -6.0), Vec2(t, 6.0), Vec2(-6.0, t), Vec2(6.0, t)}) {
      l.rects.push_back(Rect::FromBox(MakeBox(c, 0.5, 0.5, 0.0), 0.3, source++));
    }
  }
  for (int i = 0; i < 400; ++i) {
    const Vec2 c(Uniform(rng, -10.0, 10.0), Uniform(rng, -10.0, 10.0));
    if (std::abs(std::abs(c.x()) - 6.0) < 1.5 || std::abs(std::abs(c.y()) - 6.0) < 1.5) continue;
    l.rects.push_back(Rect::FromBox(MakeBox(c, Uniform(rng, 0.2, 0.6), Uniform(rng, 0.2, 0.6), Uniform(rng, -kPi, kPi)), 0.3, source++));
  }
  l.lo = Vec2(-11.0, -11.0), l.hi = Vec2(11.0, 11.0);
  return l;
}

TEST(FootprintIndex, TheRasterProvesOnlyWhatTheSearchFinds) {
  const Layout l = LargeEnclosure(14);
  ASSERT_GE(l.rects.size(), FootprintTuning{}.raster_rects);
  const FootprintIndex index(l.rects, {}, kEverything);
  EXPECT_EQ(index.WalledIn(Vec2(-10.8, -10.8), Vec2(0.3, 0.2)), std::optional<int>(1));
  EXPECT_EQ(index.WalledIn(Vec2(0.3, 0.2), Vec2(-10.8, -10.8)), std::optional<int>(0));
  EXPECT_EQ(index.WalledIn(Vec2(-10.8, -10.8), Vec2(10.8, 10.7)), std::nullopt);
  EXPECT_EQ(index.WalledIn(Vec2(-4.9, -4.9), Vec2(4.9, 4.8)), std::nullopt);
  // wherever it says apart, the search alone (no raster) finds no path; where it is silent, the
  // search finds one unless a place lies in a footprint or in a pocket
  std::mt19937_64 rng(15);
  int apart = 0, together = 0;
  auto free_point = [&] {
    Vec2 p = Draw(rng, l);
    while (index.Inside(p)) p = Draw(rng, l);
    return p;
  };
  for (int q = 0; q < 24; ++q) {
    const Vec2 a = free_point(), b = free_point();
    const std::optional<int> walled = index.WalledIn(a, b);
    const PathResult search = ShortestPath(a, b, index, std::numeric_limits<double>::infinity(),
                                           std::numeric_limits<std::uint64_t>::max(), false);
    if (walled) {
      ++apart;
      EXPECT_FALSE(search.path.has_value()) << "(" << a.x() << ", " << a.y() << ") to (" << b.x() << ", " << b.y() << ")";
      // and the search that asks it says which one is walled in
      const PathResult asking = ShortestPath(a, b, index);
      EXPECT_FALSE(asking.path.has_value());
      const bool a_inside = a.cwiseAbs().maxCoeff() < 6.0, b_inside = b.cwiseAbs().maxCoeff() < 6.0;
      if (a_inside != b_inside) {
        EXPECT_EQ(*walled, b_inside ? 1 : 0);
      }
    } else {
      together += search.path.has_value();
    }
  }
  EXPECT_GT(apart, 5);
  EXPECT_GT(together, 5);
}

TEST(ShortestPath, StopsAtTheWorkBudget) {
  const Layout l = RandomLayout(9, 400, 25.0);
  const FootprintIndex index(l.rects, {}, kEverything);
  const PathResult unlimited = ShortestPath(Vec2(-0.9, -0.9), Vec2(25.9, 25.9), index);
  ASSERT_TRUE(unlimited.path.has_value());
  EXPECT_GT(unlimited.work, 1000u);
  const PathResult limited = ShortestPath(Vec2(-0.9, -0.9), Vec2(25.9, 25.9), index, std::numeric_limits<double>::infinity(), 500);
  EXPECT_FALSE(limited.path.has_value());
  EXPECT_EQ(limited.failure, PathFailure::kBudget);
}

TEST(Simplify, DropsRepeatsAndStraightOnPoints) {
  const std::vector<Vec2> path = {Vec2(0, 0), Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(2, 1), Vec2(2, 1 + 1e-9), Vec2(2, 3)};
  const std::vector<Vec2> simple = Simplify(path);
  ASSERT_EQ(simple.size(), 3u);
  EXPECT_EQ(simple[0], Vec2(0, 0));
  EXPECT_EQ(simple[1], Vec2(2, 0));
  EXPECT_EQ(simple[2], Vec2(2, 3));
}

}  // namespace
}  // namespace imhap::plan
