// The kinematic simulator: worlds validated with paths, exact laser ray casting, unicycle
// motion within limits, collisions, odometry, determinism by seed.
#include <gtest/gtest.h>

#include <cmath>

#include "comutar/sim/simulator.hpp"

namespace comutar::sim {
namespace {

WorldSpec room() {
  auto w = parse_world(R"({"name": "room", "bounds": [-5, 5, -5, 5],
    "obstacles": [{"id": "pillar", "shape": "circle", "x": 3, "y": 0, "radius": 0.5},
                  {"id": "crate", "shape": "box", "x": 0, "y": 3, "length": 2, "width": 1}]})");
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message());
  return w.value();
}

TEST(World, ReportsEveryErrorWithItsPath) {
  std::vector<WorldIssue> issues;
  auto w = parse_world(R"({"bounds": [5, -5, 0, 1], "colour": 1,
    "obstacles": [{"shape": "circle", "x": 0, "y": 0, "radius": -1},
                  {"shape": "box", "x": "NaN", "y": 0, "length": 1, "width": 0},
                  {"shape": "hexagon", "x": 0, "y": 0},
                  {"id": "far", "shape": "circle", "x": 50, "y": 0, "radius": 1, "mass": 3}]})", &issues);
  ASSERT_FALSE(w.ok());
  auto has = [&](const std::string& path, const std::string& words) {
    return std::any_of(issues.begin(), issues.end(), [&](const WorldIssue& i) {
      return i.path == path && i.message.find(words) != std::string::npos;
    });
  };
  EXPECT_TRUE(has("/bounds", "x1 > x0")) << w.error().message();
  EXPECT_TRUE(has("/colour", "unknown key")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/0/radius", "-1 must be positive")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/1/x", "expected a number")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/1/width", "must be positive")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/2/shape", "circle")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/3/mass", "unknown key")) << w.error().message();
  EXPECT_FALSE(parse_world("{not json").ok());
  EXPECT_FALSE(load_world("/nonexistent/world.json").ok());
}

// Found by fuzz_world: an id or shape that is not a string threw out of parse_world (the
// command aborted); it is an error with its path.
TEST(World, AnIdOrShapeThatIsNotAStringIsAnError) {
  std::vector<WorldIssue> issues;
  auto w = parse_world(R"({"bounds": [-3, 3, -3, 3], "obstacles": [{"id": 3, "shape": "circle", "x": 0, "y": 0, "radius": 1},
    {"shape": [1], "x": 2, "y": 2}]})", &issues);
  ASSERT_FALSE(w.ok());
  auto has = [&](const std::string& path) {
    return std::any_of(issues.begin(), issues.end(),
                       [&](const WorldIssue& i) { return i.path == path && i.message == "expected a string"; });
  };
  EXPECT_TRUE(has("/obstacles/0/id")) << w.error().message();
  EXPECT_TRUE(has("/obstacles/1/shape")) << w.error().message();
  w = parse_world(R"({"bounds": [-3, 3, -3, 3], "boxes": [{"id": {}, "x": 1, "y": 1, "length": 0.5, "width": 0.5}]})",
                  &issues);
  ASSERT_FALSE(w.ok());
  EXPECT_TRUE(has("/boxes/0/id")) << w.error().message();
}

TEST(World, RejectsWhatTheWorldSchemaRejects) {
  auto w = load_world(std::string(COMUTAR_SOURCE_DIR) + "/test/data/schema_invalid/negative_radius_world.json");
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message().find("/obstacles/0/radius"), std::string::npos) << w.error().message();
  EXPECT_TRUE(load_world(std::string(COMUTAR_SOURCE_DIR) + "/scenarios/transport_survey/world.json").ok());
}

TEST(World, OverlappingObstaclesAreAnErrorUnlessAllowed) {
  const char* text = R"({"bounds": [-5, 5, -5, 5], %s "obstacles": [
    {"id": "c1", "shape": "circle", "x": 0, "y": 0, "radius": 1},
    {"id": "c2", "shape": "circle", "x": 1.5, "y": 0, "radius": 1},
    {"id": "b1", "shape": "box", "x": 3, "y": 3, "length": 2, "width": 1, "theta": 0.7853981633974483},
    {"id": "b2", "shape": "box", "x": 3.9, "y": 3.9, "length": 2, "width": 1},
    {"id": "far", "shape": "box", "x": -3.5, "y": -3.5, "length": 1, "width": 1}]})";
  char buf[1024];
  std::snprintf(buf, sizeof buf, text, "");
  std::vector<WorldIssue> issues;
  auto w = parse_world(buf, &issues);
  ASSERT_FALSE(w.ok());
  ASSERT_EQ(issues.size(), 2u) << w.error().message();
  EXPECT_EQ(issues[0].path, "/obstacles/1");
  EXPECT_NE(issues[0].message.find("overlaps obstacle 'c1'"), std::string::npos);
  EXPECT_EQ(issues[1].path, "/obstacles/3");
  EXPECT_NE(issues[1].message.find("overlaps obstacle 'b1'"), std::string::npos);
  std::snprintf(buf, sizeof buf, text, "\"allow_overlap\": true,");
  EXPECT_TRUE(parse_world(buf).ok());
  // Exact tests against a unit circle at the origin and a 1 m x 1 m box on the diagonal.
  Obstacle circle{Obstacle::Shape::kCircle, "c", 0, 0, 1.0};
  Obstacle box{Obstacle::Shape::kBox, "b", 1.2, 1.2, 0, 1, 1, 0};
  EXPECT_TRUE(overlap(circle, box)) << "its corner (0.7, 0.7) is 0.99 from the centre";
  box.theta = M_PI / 4;
  EXPECT_FALSE(overlap(circle, box)) << "turned 45 degrees it shows a face 1.197 away";
  Obstacle tilted{Obstacle::Shape::kBox, "t", 1.9, 1.9, 0, 1, 1, 0};
  EXPECT_TRUE(overlap(box, tilted)) << "a corner of the tilted box enters the other";
  tilted.x = tilted.y = 2.3;
  EXPECT_FALSE(overlap(box, tilted));
}

TEST(Simulator, LaserMeasuresWallsCirclesBoxesAndRobots) {
  Simulator sim(room(), 0.05, 1);
  EXPECT_NEAR(*sim.cast(0, 0, 0.0, 10), 2.5, 1e-9) << "the pillar at x=3, r=0.5";
  EXPECT_NEAR(*sim.cast(0, 0, M_PI / 2, 10), 2.5, 1e-9) << "the crate's near face at y=2.5";
  EXPECT_NEAR(*sim.cast(0, 0, M_PI, 10), 5.0, 1e-9) << "the west wall";
  EXPECT_NEAR(*sim.cast(0, 0, -M_PI / 4, 10), 5.0 * std::sqrt(2.0), 1e-9) << "the corner";
  EXPECT_FALSE(sim.cast(0, 0, M_PI, 4.0).has_value()) << "beyond max range";
  RobotSpec other{"r2", {-2, 0, 0}};
  ASSERT_TRUE(sim.add_robot(other).ok());
  EXPECT_NEAR(*sim.cast(0, 0, M_PI, 10), 1.8, 1e-9) << "r2's footprint";
  EXPECT_NEAR(*sim.cast(0, 0, M_PI, 10, "r2"), 5.0, 1e-9);
}

TEST(Simulator, ScanIsWhatTheLaserSees) {
  Simulator sim(room(), 0.05, 1);
  RobotSpec r{"r1", {0, 0, 0}};
  r.laser.beams = 3;
  r.laser.fov = M_PI;
  ASSERT_TRUE(sim.add_robot(r).ok());
  Devices d = sim.devices("r1");
  ASSERT_NE(d.range_sensor, nullptr);
  auto scan = d.range_sensor->scan(0.0);
  ASSERT_TRUE(scan.has_value());
  ASSERT_EQ(scan->ranges.size(), 3u);
  EXPECT_NEAR(scan->ranges[0], 5.0, 1e-5) << "facing -y: the south wall";
  EXPECT_NEAR(scan->ranges[1], 2.5, 1e-5) << "ahead: the pillar";
  EXPECT_NEAR(scan->ranges[2], 2.5, 1e-5) << "facing +y: the crate";
  sim.halt_laser("r1");
  EXPECT_FALSE(d.range_sensor->scan(0.1).has_value());
  EXPECT_EQ(sim.devices("ghost").range_sensor, nullptr);
}

TEST(Simulator, MotionRespectsLimitsAndObstacles) {
  Simulator sim(room(), 0.1, 1);
  RobotSpec r{"r1", {0, 0, 0}};
  r.max_linear_velocity = 0.5;
  r.max_linear_acceleration = 1.0;
  ASSERT_TRUE(sim.add_robot(r).ok());
  Devices d = sim.devices("r1");
  d.drive->command(2.0, 0.0);  // asks for more than the robot can
  sim.step();
  EXPECT_NEAR(sim.pose("r1")->x, 0.01, 1e-9) << "accelerates at 1 m/s^2 for 0.1 s";
  for (int i = 0; i < 100; ++i) sim.step();
  // The pillar's surface is at 2.5, the footprint's radius 0.2: it stops short of 2.3.
  EXPECT_LE(sim.pose("r1")->x, 2.3 + 1e-9);
  EXPECT_GT(sim.pose("r1")->x, 2.2);
  auto odom = d.odometry->pose(sim.time());
  EXPECT_NEAR(odom->pose.x, sim.pose("r1")->x, 1e-9) << "noise-free odometry follows the truth";
  d.drive->command(0.0, 1.0);
  for (int i = 0; i < 10; ++i) sim.step();
  EXPECT_GT(sim.pose("r1")->theta, 0.5) << "it can still turn in place";
}

TEST(Simulator, RefusesImpossiblePlacements) {
  Simulator sim(room(), 0.1, 1);
  EXPECT_FALSE(sim.add_robot({"in_pillar", {3, 0, 0}}).ok());
  EXPECT_FALSE(sim.add_robot({"in_wall", {4.9, 0, 0}}).ok());
  EXPECT_FALSE(sim.add_robot({"nan", {std::nan(""), 0, 0}}).ok());
  RobotSpec neg{"neg", {0, 0, 0}};
  neg.radius = -1;
  EXPECT_FALSE(sim.add_robot(neg).ok());
  ASSERT_TRUE(sim.add_robot({"r1", {0, 0, 0}}).ok());
  EXPECT_FALSE(sim.add_robot({"r1", {1, 1, 0}}).ok()) << "duplicate id";
  EXPECT_FALSE(sim.add_robot({"r2", {0.1, 0, 0}}).ok()) << "overlaps r1";
}

// A 1.2 m x 0.6 m box of `mass` kg with its -x face at x = 0 (friction 0.8: 5 kg resists 39 N).
WorldSpec box_world(double mass) {
  char text[512];
  std::snprintf(text, sizeof text, R"({"bounds": [-5, 8, -5, 5],
    "boxes": [{"id": "big", "x": 0.3, "y": 0, "length": 0.6, "width": 1.2, "mass": %g, "friction": 0.8}]})", mass);
  auto w = parse_world(text);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message());
  return w.value();
}

// Drives every robot straight ahead for `seconds`; returns how far the box moved along x.
double push(Simulator& sim, const std::vector<std::string>& robots, double seconds) {
  const double x0 = sim.box("big")->x;
  for (const auto& r : robots) sim.devices(r).drive->command(0.3, 0.0);
  for (int i = 0; i < static_cast<int>(seconds / sim.time_step()); ++i) sim.step();
  return sim.box("big")->x - x0;
}

TEST(World, MovableBoxesAreValidatedWithTheirPaths) {
  std::vector<WorldIssue> issues;
  auto w = parse_world(R"({"bounds": [-5, 5, -5, 5],
    "obstacles": [{"id": "pillar", "shape": "circle", "x": 2, "y": 0, "radius": 0.5}],
    "boxes": [{"id": "b0", "x": 2, "y": 0.2, "length": 1, "width": 1},
              {"id": "b1", "x": -2, "y": 0, "length": 1, "width": 1, "mass": -3},
              {"id": "b2", "x": 4.8, "y": 0, "length": 1, "width": 1},
              {"id": "b3", "x": -2.2, "y": 0.3, "length": 1, "width": 1, "colour": "blue"},
              {"id": "pillar", "x": 0, "y": -3, "length": 1, "width": 0}]})", &issues);
  ASSERT_FALSE(w.ok());
  auto has = [&](const std::string& path, const std::string& words) {
    return std::any_of(issues.begin(), issues.end(), [&](const WorldIssue& i) {
      return i.path == path && i.message.find(words) != std::string::npos;
    });
  };
  EXPECT_TRUE(has("/boxes/0", "overlaps obstacle 'pillar'")) << w.error().message();
  EXPECT_TRUE(has("/boxes/1/mass", "must be positive")) << w.error().message();
  EXPECT_TRUE(has("/boxes/2", "inside the world's bounds")) << w.error().message();
  EXPECT_TRUE(has("/boxes/3", "overlaps box 'b1'")) << w.error().message();
  EXPECT_TRUE(has("/boxes/3/colour", "unknown key")) << w.error().message();
  EXPECT_TRUE(has("/boxes/4/width", "must be positive")) << w.error().message();
}

TEST(Simulator, OneRobotCannotPushTheHeavyBoxTwoCan) {
  {
    Simulator sim(box_world(5.0), 0.05, 1);
    ASSERT_TRUE(sim.add_robot({"left", {-0.5, 0.3, 0}}).ok());
    EXPECT_NEAR(push(sim, {"left"}, 5.0), 0.0, 1e-12) << "20 N against 39 N of friction";
    EXPECT_NEAR(sim.pose("left")->x, -0.2, 2e-3) << "it drives up to the face and stalls there";
    EXPECT_TRUE(sim.pushers("big").empty());
  }
  {
    Simulator sim(box_world(5.0), 0.05, 1);
    ASSERT_TRUE(sim.add_robot({"left", {-0.5, 0.3, 0}}).ok());
    ASSERT_TRUE(sim.add_robot({"right", {-0.5, -0.3, 0}}).ok());
    const double moved = push(sim, {"left", "right"}, 5.0);
    EXPECT_GT(moved, 1.0) << "40 N together beat 39 N";
    EXPECT_NEAR(sim.box("big")->theta, 0.0, 1e-6) << "a symmetric push does not turn the box";
    EXPECT_NEAR(sim.box("big")->y, 0.0, 1e-6);
    EXPECT_EQ(sim.pushers("big").size(), 2u);
    EXPECT_NEAR(sim.pose("left")->x, sim.box("big")->x - 0.5, 2e-3) << "the pushers stay at the face";
  }
  {
    Simulator sim(box_world(2.0), 0.05, 1);
    ASSERT_TRUE(sim.add_robot({"middle", {-0.5, 0.0, 0}}).ok());
    EXPECT_GT(push(sim, {"middle"}, 5.0), 1.0) << "one robot moves a light box";
    EXPECT_NEAR(sim.box("big")->theta, 0.0, 1e-6);
  }
  {
    Simulator sim(box_world(2.0), 0.05, 1);
    ASSERT_TRUE(sim.add_robot({"left", {-0.5, 0.3, 0}}).ok());
    EXPECT_GT(push(sim, {"left"}, 2.0), 0.1);
    EXPECT_LT(sim.box("big")->theta, -0.05) << "pushed off centre, on its left half, the box turns clockwise";
  }
}

TEST(Simulator, BoxesStopAtWallsAndAreSeenByTheLaser) {
  Simulator sim(box_world(1.0), 0.05, 1);
  ASSERT_TRUE(sim.add_robot({"r1", {-0.5, 0, 0}}).ok());
  auto scan = sim.devices("r1").range_sensor->scan(0);
  ASSERT_TRUE(scan.has_value());
  EXPECT_NEAR(scan->ranges[90], 0.5, 1e-6) << "the middle beam meets the box's face";
  push(sim, {"r1"}, 60.0);
  EXPECT_LE(sim.box("big")->x + 0.3, 8.0 + 1e-9) << "the box stops at the wall";
  EXPECT_GT(sim.box("big")->x + 0.3, 7.9);
  EXPECT_FALSE(sim.add_robot({"r2", {sim.box("big")->x, 0, 0}}).ok()) << "no robot may start inside a box";
}

TEST(Simulator, SameSeedSameRun) {
  auto run = [](unsigned seed) {
    Simulator sim(room(), 0.05, seed);
    RobotSpec r{"r1", {-2, -2, 0.3}};
    r.odometry_noise = 0.05;
    r.laser.noise_stddev = 0.01;
    EXPECT_TRUE(sim.add_robot(r).ok());
    Devices d = sim.devices("r1");
    d.drive->command(0.4, 0.2);
    for (int i = 0; i < 50; ++i) sim.step();
    return std::make_pair(d.odometry->pose(0)->pose.x, d.range_sensor->scan(0)->ranges[90]);
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

}  // namespace
}  // namespace comutar::sim

namespace comutar::sim {
namespace {

// The broad phase (a grid of robots, beams pruned to the shapes they may meet) changes no
// result: among 150 robots driving about a cluttered world, every beam of every scan equals a
// ray cast alone against every shape, bit for bit, and no two robots ever overlap.
TEST(Simulator, PrunedScansAndContactsAmongManyRobotsAreExact) {
  WorldSpec w{"crowd", -15, 15, -12, 12, {}, {}, false};
  for (int i = 0; i < 12; ++i) {
    Obstacle o;
    o.id = "o" + std::to_string(i);
    o.shape = i % 2 ? Obstacle::Shape::kBox : Obstacle::Shape::kCircle;
    o.x = -13 + 2.3 * i;
    o.y = i % 3 == 0 ? 6.0 : -6.0;
    o.radius = 0.4;
    o.length = 1.2;
    o.width = 0.5;
    o.theta = 0.3 * i;
    w.obstacles.push_back(o);
  }
  MovableBox box;
  box.shape.id = "b0";
  box.shape.shape = Obstacle::Shape::kBox;
  box.shape.x = 0.0;
  box.shape.y = 10.0;
  box.shape.length = 1.0;
  box.shape.width = 1.0;
  w.boxes.push_back(box);
  Simulator sim(w, 0.05, 7);
  std::vector<std::string> ids;
  std::vector<Devices> devices;
  for (int i = 0; i < 176; ++i) {
    RobotSpec r{"r" + std::to_string(i), {-14.0 + 1.3 * (i % 22), -10.5 + 1.4 * (i / 22), 0.4 * i}};
    r.laser.beams = 91;
    r.laser.fov = i % 2 ? M_PI : 2 * M_PI - 0.01;  // half and nearly full turns: the wrap-around
    if (!sim.add_robot(r).ok()) continue;  // a spot on an obstacle
    ids.push_back(r.id);
    devices.push_back(sim.devices(r.id));
    devices.back().drive->command(0.5 * ((i % 3) - 1), 0.7 * ((i % 5) - 2));
  }
  std::size_t hits = 0;
  for (int step = 0; step < 60; ++step) {
    sim.step();
    if (step % 10 != 0) continue;
    for (std::size_t i = 0; i < ids.size(); i += 7) {
      const auto scan = devices[i].range_sensor->scan(sim.time());
      ASSERT_TRUE(scan.has_value());
      const Pose2D p = *sim.pose(ids[i]);
      for (std::size_t k = 0; k < scan->ranges.size(); ++k) {
        const double a = p.theta + scan->angle_min + static_cast<double>(k) * static_cast<double>(scan->angle_increment);
        const auto alone = sim.cast(p.x, p.y, a, scan->range_max, ids[i]);
        const float expected = alone ? static_cast<float>(*alone) : std::numeric_limits<float>::infinity();
        ASSERT_EQ(scan->ranges[k], expected) << ids[i] << " beam " << k << " at step " << step;
        hits += alone.has_value();
      }
    }
    for (std::size_t i = 0; i < ids.size(); ++i) {
      for (std::size_t j = i + 1; j < ids.size(); ++j) {
        const Pose2D a = *sim.pose(ids[i]), b = *sim.pose(ids[j]);
        ASSERT_GE(std::hypot(a.x - b.x, a.y - b.y), 2 * RobotSpec{}.radius - 1e-9) << ids[i] << " and " << ids[j] << " overlap";
      }
    }
  }
  EXPECT_GE(ids.size(), 150u);
  EXPECT_GT(hits, 1000u) << "the scans saw robots, obstacles and walls";
}

}  // namespace
}  // namespace comutar::sim
