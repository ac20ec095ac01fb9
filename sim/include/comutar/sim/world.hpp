// The simulator's world: static obstacles in a planar, walled area. Worlds are JSON files,
// validated like manifests (every error with its JSON path).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "comutar/result.hpp"

namespace comutar::sim {

struct Obstacle {
  enum class Shape { kCircle, kBox } shape = Shape::kCircle;
  std::string id;
  double x = 0.0, y = 0.0;
  double radius = 0.0;                       // circle
  double length = 0.0, width = 0.0, theta = 0.0;  // box (length along its own x axis)
};

// A box robots can push. It slides on the floor with Coulomb friction: it moves only while the
// robots pushing it together exert more than mu * m * g, so a heavy box needs several robots.
struct MovableBox {
  Obstacle shape;  // kBox; its pose is the start pose
  double mass = 1.0;      // kg
  double friction = 0.5;  // Coulomb coefficient against the floor
  double resistance() const { return friction * mass * 9.81; }  // N
};

struct WorldSpec {
  std::string name;
  double x0 = -10.0, x1 = 10.0, y0 = -10.0, y1 = 10.0;  // walls around the area
  std::vector<Obstacle> obstacles;
  std::vector<MovableBox> boxes;
  bool allow_overlap = false;  // static obstacles may overlap only when the world says so
};

// Do two obstacles overlap? Exact for circles and oriented boxes (separating axes).
bool overlap(const Obstacle& a, const Obstacle& b);

struct WorldIssue {
  std::string path;
  std::string message;
};

// Parses and validates: positive sizes, finite numbers, obstacles inside the walls and not
// overlapping each other (unless "allow_overlap": true), unknown keys. Movable boxes never
// overlap anything, allow_overlap or not.
Result<WorldSpec> parse_world(const std::string& json_text, std::vector<WorldIssue>* issues = nullptr);
Result<WorldSpec> load_world(const std::filesystem::path& file);

}  // namespace comutar::sim
