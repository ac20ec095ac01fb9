// The live dashboard (`comutar dispatcher --http PORT`, docs/dashboard.md): the page's files
// from share/comutar/web, and what it shows, from the dispatcher and the fleet view:
//   GET /                 the page (index.html, dashboard.js, dashboard.css)
//   GET /api/fleet        one snapshot {"t", "seq", "dispatcher", "robots", "boxes", "tasks", "kinds", "auctions"}
//   GET /api/events       the snapshots as Server-Sent Events, five a second
//   GET /api/world        the world file given with --world (404 without)
// One thread makes each snapshot once; every client's stream sends the newest, so fifty clients
// cost fifty writes, not fifty snapshots.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "dispatch/dispatcher.hpp"
#include "dispatch/fleet_view.hpp"

namespace httplib {
class Server;  // cpp-httplib stays inside dispatch/'s sources: the apps that include this never see it
}

namespace comutar {

struct DashboardOptions {
  std::filesystem::path web_dir;   // the page's files; empty: the API only
  std::optional<nlohmann::json> world;  // drawn on the map (the simulator's world file format)
  double period = 0.2;             // s between snapshots
};

class Dashboard {
 public:
  Dashboard(Dispatcher& dispatcher, FleetView* fleet, DashboardOptions options);
  ~Dashboard();  // ends every stream
  Dashboard(const Dashboard&) = delete;
  Dashboard& operator=(const Dashboard&) = delete;

  void add_routes(httplib::Server& server);
  // Streams open now (for tests and logs).
  int streams() const { return streams_.load(); }
  void stop();

 private:
  void snapshot_loop();
  nlohmann::json snapshot(std::uint64_t seq);
  // Waits up to `seconds` for a snapshot newer than `seen`; false once stopping.
  bool next(std::uint64_t& seen, std::string& body, double seconds);

  Dispatcher& dispatcher_;
  FleetView* fleet_;
  DashboardOptions options_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t seq_ = 0;
  std::string latest_;  // the newest snapshot, serialized
  bool stopping_ = false;
  std::atomic<int> streams_{0};
  std::thread thread_;
};

// The directory of the page's files: `configured` when given; else share/comutar/web beside the
// running executable's prefix (an installed comutar), else the source tree's (a build tree).
std::filesystem::path default_web_dir();

}  // namespace comutar
