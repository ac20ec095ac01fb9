#include "dispatch/dashboard.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <map>

#include "dispatch/task_json.hpp"

#ifndef COMUTAR_SOURCE_WEB_DIR
#define COMUTAR_SOURCE_WEB_DIR ""
#endif

namespace comutar {

namespace {

using json = nlohmann::json;

// The task kinds the robots present accomplish, each with what a task may set (from their
// presence, the first robot's declaration of a parameter kept): the page's submission form.
json kinds_json(const json& robots) {
  std::map<std::string, std::map<std::string, json>> kinds;
  for (const json& r : robots) {
    if (!r.value("present", false)) continue;
    for (const json& a : r["actions"]) {
      for (const json& k : a["tasks"]) {
        auto& params = kinds[k.get<std::string>()];
        for (const json& p : a["params"]) params.try_emplace(p["name"].get<std::string>(), p);
      }
    }
  }
  json out = json::object();
  for (auto& [kind, params] : kinds) {
    json list = json::array();
    for (auto& [name, p] : params) list.push_back(std::move(p));
    out[kind] = std::move(list);
  }
  return out;
}

json bid_json(const Bid& b) {
  return {{"bidder", b.bidder}, {"instance", b.instance}, {"cost", b.cost}, {"coalition", b.coalition}};
}

// The newest rounds first, each with its bids (cheapest first), refusals and winner.
json auctions_json(const std::vector<AuctionRecord>& records) {
  json out = json::array();
  for (auto it = records.rbegin(); it != records.rend(); ++it) {
    const AuctionOutcome& o = it->outcome;
    std::vector<Bid> bids = o.bids;
    std::sort(bids.begin(), bids.end(), [](const Bid& a, const Bid& b) { return a.cost < b.cost; });
    json j{{"t", it->t}, {"task", it->task_id}, {"kind", it->kind}, {"messages", o.messages},
           {"round_tasks", o.round_tasks}, {"refusals", o.refusals}, {"bids", json::array()}};
    for (const Bid& b : bids) j["bids"].push_back(bid_json(b));
    j["winner"] = o.winner ? bid_json(*o.winner) : json(nullptr);
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace

std::filesystem::path default_web_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "comutar" / "web";
    if (std::filesystem::exists(installed / "index.html", ec)) return installed;
  }
  const std::filesystem::path source = COMUTAR_SOURCE_WEB_DIR;
  if (!source.empty() && std::filesystem::exists(source / "index.html", ec)) return source;
  return {};
}

Dashboard::Dashboard(Dispatcher& dispatcher, FleetView* fleet, DashboardOptions options)
    : dispatcher_(dispatcher), fleet_(fleet), options_(std::move(options)) {
  thread_ = std::thread([this] { snapshot_loop(); });
}

Dashboard::~Dashboard() {
  stop();
  if (thread_.joinable()) thread_.join();
}

void Dashboard::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
}

json Dashboard::snapshot(std::uint64_t seq) {
  json s{{"seq", seq}, {"t", dispatcher_.now()}};
  s["dispatcher"] = {{"id", dispatcher_.id()}, {"active", dispatcher_.active()}};
  s["robots"] = fleet_ != nullptr ? fleet_->robots() : json::array();
  s["boxes"] = fleet_ != nullptr ? fleet_->boxes() : json::array();
  json tasks = json::array();
  for (const TaskStatusMessage& t : dispatcher_.table()) tasks.push_back(task_to_json(t, true));
  s["tasks"] = std::move(tasks);
  s["kinds"] = kinds_json(s["robots"]);
  s["auctions"] = auctions_json(dispatcher_.auctions());
  return s;
}

void Dashboard::snapshot_loop() {
  for (std::uint64_t seq = 1;; ++seq) {
    std::string body = snapshot(seq).dump();
    std::unique_lock<std::mutex> lock(mutex_);
    latest_ = std::move(body);
    seq_ = seq;
    changed_.notify_all();
    if (changed_.wait_for(lock, std::chrono::duration<double>(options_.period), [this] { return stopping_; })) return;
  }
}

bool Dashboard::next(std::uint64_t& seen, std::string& body, double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return stopping_ || seq_ > seen; });
  if (stopping_ || seq_ <= seen) return false;
  seen = seq_;
  body = latest_;
  return true;
}

void Dashboard::add_routes(httplib::Server& server) {
  server.Get("/api/fleet", [this](const httplib::Request&, httplib::Response& res) {
    std::uint64_t seen = 0;
    std::string body;
    if (!next(seen, body, 5.0)) {
      res.status = 503;
      res.set_content(json{{"error", "the dashboard is stopping"}}.dump() + "\n", "application/json");
      return;
    }
    res.set_content(body + "\n", "application/json");
  });
  server.Get("/api/world", [this](const httplib::Request&, httplib::Response& res) {
    if (!options_.world) {
      res.status = 404;
      res.set_content(json{{"error", "no world: start the dispatcher with --world FILE to draw one"}}.dump() + "\n",
                      "application/json");
      return;
    }
    res.set_content(options_.world->dump() + "\n", "application/json");
  });
  server.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    auto seen = std::make_shared<std::uint64_t>(0);
    ++streams_;
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, seen](std::size_t, httplib::DataSink& sink) {
          std::string body;
          // A quiet second (none made: stopping) ends the stream; a client gone fails the write.
          if (!next(*seen, body, 1.0)) return false;
          const std::string event = "id: " + std::to_string(*seen) + "\nevent: snapshot\ndata: " + body + "\n\n";
          return sink.is_writable() && sink.write(event.data(), event.size());
        },
        [this](bool) { --streams_; });
  });
  if (!options_.web_dir.empty()) server.set_mount_point("/", options_.web_dir.string());
}

}  // namespace comutar
