#include "ros2/occupancy.hpp"

#include <cmath>
#include <map>
#include <string>
#include <utility>

namespace comutar::ros2 {
namespace {

struct Rect {
  std::uint32_t c0 = 0, c1 = 0;  // columns [c0, c1)
  std::uint32_t r0 = 0, r1 = 0;  // rows [r0, r1)
};

ObstacleShape box_of(const Rect& r, const OccupancyGrid& g) {
  const double res = g.resolution;
  const double cx = 0.5 * (r.c0 + r.c1) * res;
  const double cy = 0.5 * (r.r0 + r.r1) * res;
  const double c = std::cos(g.origin_yaw), s = std::sin(g.origin_yaw);
  ObstacleShape b;
  b.kind = ObstacleShape::Kind::kBox;
  b.x = g.origin_x + c * cx - s * cy;
  b.y = g.origin_y + s * cx + c * cy;
  b.length = (r.c1 - r.c0) * res;
  b.width = (r.r1 - r.r0) * res;
  b.theta = g.origin_yaw;
  return b;
}

}  // namespace

Result<std::vector<ObstacleShape>> obstacles_of(const OccupancyGrid& grid, int occupied_from) {
  if (grid.width == 0 || grid.height == 0) {
    return Error(ErrorCode::kInvalidArgument, "the map has no cells (" + std::to_string(grid.width) + " x " +
                                                  std::to_string(grid.height) + ")");
  }
  if (!(grid.resolution > 0.0F) || !std::isfinite(grid.resolution)) {
    return Error(ErrorCode::kInvalidArgument, "the map's resolution must be positive, not " + std::to_string(grid.resolution));
  }
  const std::size_t cells = static_cast<std::size_t>(grid.width) * grid.height;
  if (grid.data.size() != cells) {
    return Error(ErrorCode::kInvalidArgument, "the map has " + std::to_string(grid.data.size()) + " cells of data for " +
                                                  std::to_string(grid.width) + " x " + std::to_string(grid.height));
  }
  std::vector<ObstacleShape> out;
  // Runs still open from the rows below, by their columns; closed when a row lacks them.
  std::map<std::pair<std::uint32_t, std::uint32_t>, Rect> open;
  for (std::uint32_t row = 0; row <= grid.height; ++row) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, Rect> next;
    if (row < grid.height) {
      const std::int8_t* cell = grid.data.data() + static_cast<std::size_t>(row) * grid.width;
      for (std::uint32_t c = 0; c < grid.width;) {
        if (cell[c] < occupied_from) {
          ++c;
          continue;
        }
        std::uint32_t end = c;
        while (end < grid.width && cell[end] >= occupied_from) ++end;
        const auto key = std::make_pair(c, end);
        auto it = open.find(key);
        Rect r = it != open.end() ? it->second : Rect{c, end, row, row};
        if (it != open.end()) open.erase(it);
        r.r1 = row + 1;
        next.emplace(key, r);
        c = end;
      }
    }
    for (const auto& [key, r] : open) out.push_back(box_of(r, grid));
    open = std::move(next);
  }
  return out;
}

}  // namespace comutar::ros2
