// The simulator's broad phase (issue #20 item 4): discs (robots' footprints) filed by cell of a
// uniform grid over the world, so that a contact test or a laser scan looks at the robots near
// it instead of at every robot. A query visits every disc filed in a cell that comes within
// `reach` of a point; the caller tests the exact distance, so the grid only ever prunes what
// cannot touch.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace comutar::sim {

template <class T>
class DiscGrid {
 public:
  static constexpr double kMaxCells = 1 << 20;  // a huge world gets larger cells, not more memory

  // Files every item of `items` (pointers) at `centre(item)` (a pair x, y) in a grid of `cell`
  // metres over [x0, x1] x [y0, y1]. Items outside the rectangle are filed in its border cells.
  template <class Items, class Centre>
  void build(double x0, double y0, double x1, double y1, double cell, const Items& items, Centre centre) {
    const double width = std::max(x1 - x0, 1e-9), height = std::max(y1 - y0, 1e-9);
    cell_ = std::max(cell, std::sqrt(width * height / kMaxCells));
    x0_ = x0;
    y0_ = y0;
    const int nx = std::max(1, static_cast<int>(std::ceil(width / cell_)));
    const int ny = std::max(1, static_cast<int>(std::ceil(height / cell_)));
    if (nx != nx_ || ny != ny_) {
      nx_ = nx;
      ny_ = ny;
      cells_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), {});
    } else {
      for (auto& c : cells_) c.clear();
    }
    for (const auto& item : items) {
      const auto [x, y] = centre(*item);
      cells_[index(column(x), row(y))].push_back(&*item);
    }
  }
  // f(item) for every item filed in a cell that comes within `reach` of (x, y).
  template <class F>
  void near(double x, double y, double reach, F f) const {
    const int c0 = column(x - reach), c1 = column(x + reach), r0 = row(y - reach), r1 = row(y + reach);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        for (const T* item : cells_[index(c, r)]) f(item);
      }
    }
  }

 private:
  // Clamped as doubles first: a far point is a border cell, never an overflowing cast.
  int column(double x) const { return static_cast<int>(std::clamp(std::floor((x - x0_) / cell_), 0.0, nx_ - 1.0)); }
  int row(double y) const { return static_cast<int>(std::clamp(std::floor((y - y0_) / cell_), 0.0, ny_ - 1.0)); }
  std::size_t index(int c, int r) const { return static_cast<std::size_t>(r) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(c); }

  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<const T*>> cells_;
};

}  // namespace comutar::sim
