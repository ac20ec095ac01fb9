// Shared helpers for comutar's tests: where things were built, an in-process resource
// directory, and scripted devices that stand in for the simulator's sensors.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "comutar/testing.hpp"
#include "plugin/catalog.hpp"
#include "manifest/manifest.hpp"
#include "plugin/plugin_loader.hpp"
#include "robot/robot.hpp"

namespace comutar::test {

inline std::string plugin_file(const std::string& name) {
  return std::string(COMUTAR_PLUGIN_DIR) + "/lib" + name + ".so";
}
inline std::string test_plugin_file(const std::string& name) {
  return std::string(COMUTAR_TEST_PLUGIN_DIR) + "/lib" + name + ".so";
}
inline std::string source_path(const std::string& rel) { return std::string(COMUTAR_SOURCE_DIR) + "/" + rel; }

// Polls `done` until it holds or `timeout` passes: tests wait for events, never a fixed time.
inline bool wait_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// Robots and the environment of one test, resolved in process.
class Directory final : public ResourceDirectory {
 public:
  ResourceLedger* ledger_of_robot(std::string_view id) override {
    auto it = robots.find(std::string(id));
    return it == robots.end() ? nullptr : &it->second->ledger();
  }
  ResourceLedger* environment_ledger() override { return &environment; }
  std::map<std::string, Robot*> robots;
  ResourceLedger environment{"environment"};
};

// Parses a robot manifest that must be valid, failing the test with every error otherwise.
inline RobotManifest robot_manifest(const std::string& json) {
  auto m = parse_robot_manifest(json);
  EXPECT_TRUE(m.ok()) << m.error_text();
  return m.value.value_or(RobotManifest{});
}

// Composes a robot that must compose.
inline std::unique_ptr<Robot> compose(const std::string& json, const Catalog& catalog, Directory& dir,
                                      Devices devices = {}) {
  auto robot = Robot::compose(robot_manifest(json), catalog, dir, devices);
  EXPECT_TRUE(robot.ok()) << (robot.ok() ? "" : robot.error().message());
  if (!robot.ok()) return nullptr;
  auto r = std::move(*robot);
  dir.robots[r->id()] = r.get();
  return r;
}

// The SDK's scripted devices (comutar/testing.hpp), under the names the tests know.
using ScriptedRangeSensor = testkit::ScriptedRangeSensor;
using ScriptedOdometry = testkit::ScriptedOdometry;

}  // namespace comutar::test

namespace comutar::test {

// A DDS domain id no other test of this binary uses: `base` plus the test's position in the
// binary's test list. ctest runs tests in parallel processes, and binaries use disjoint ranges
// [base, last]: a binary that outgrows its range fails its test here, instead of sharing a
// domain with another binary's test running at the same time (security_dds_tests once reached
// interop_tests' first domain).
inline int unique_domain(int base, int last) {
  const ::testing::UnitTest* unit = ::testing::UnitTest::GetInstance();
  const ::testing::TestInfo* current = unit->current_test_info();
  int index = 0;
  for (int s = 0; s < unit->total_test_suite_count(); ++s) {
    const ::testing::TestSuite* suite = unit->GetTestSuite(s);
    for (int t = 0; t < suite->total_test_count(); ++t) {
      const ::testing::TestInfo* info = suite->GetTestInfo(t);
      if (std::string(info->test_suite_name()) == current->test_suite_name() && std::string(info->name()) == current->name()) {
        if (base + index > last) {
          ADD_FAILURE() << "this binary's tests need more DDS domains than " << base << " to " << last
                        << ": widen its range where it calls unique_domain (test " << index + 1 << ")";
        }
        return base + index;
      }
      ++index;
    }
  }
  return base + index;
}

}  // namespace comutar::test
