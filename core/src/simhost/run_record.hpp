// What a run on the simulator records, embedded or one process per robot, and how it is
// written: CSV logs and, with gnuplot, the paper's figures (trajectories over the world, running
// actions per robot with the faults marked, the position resource's availability, task progress).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "comutar/result.hpp"
#include "comutar/sim/simulator.hpp"
#include "manifest/manifest.hpp"
#include "robot/robot.hpp"

namespace comutar::simhost {

struct RunRecord {
  struct Row {
    double t;
    std::string robot;
    Pose2D pose;
    std::size_t active;
    std::string actions;  // '|'-joined active instances
    MotionReport motion;  // the dynamic window of its last control tick (embedded only)
  };
  struct ProgressRow {
    double t;
    std::string robot, instance;
    double progress;
  };
  struct BoxRow {
    double t;
    sim::Obstacle box;
  };
  std::vector<std::string> robots;
  bool motion = false;  // rows carry the robots' dynamic windows
  std::vector<Row> rows;
  std::vector<BoxRow> boxes;
  std::vector<ProgressRow> progress;
  std::vector<double> faults;  // when the fault schedule struck
  // Where the tasks are, for the trajectories figure: points (a transport's pick and drop, a
  // box's goal) and areas (a survey's).
  struct Mark {
    std::string label;
    double x, y;
  };
  struct Area {
    std::string label;
    double x0, x1, y0, y1;
  };
  std::vector<Mark> marks;
  std::vector<Area> areas;
};

// Fills record.marks and record.areas from the scenario's tasks, each task's parameters completed
// by those of the robot instances of its kind's action (a scripted task has none of its own).
void mark_tasks(const ScenarioManifest& scenario, RunRecord& record);

// The end of a robot's summary line, the same embedded and across processes:
// ", 3 stall(s), stopped: no admissible motion, has not moved for 12.0 s (why)".
std::string motion_summary(std::size_t stalls, const std::string& stopped, double still_for,
                           const std::string& still_because);

// Writes trajectory.csv, progress.csv, boxes.csv, world.dat and, with `images`, the PNG figures
// into `out`; says what it wrote in `lines`.
Status write_run_outputs(const std::filesystem::path& out, const sim::WorldSpec& world, const RunRecord& record,
                         bool images, std::vector<std::string>& lines);

}  // namespace comutar::simhost
