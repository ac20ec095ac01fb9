// `comutar announce`: a task (or a file's tasks, in one joint round) auctioned on a DDS domain.
#include "commands.hpp"

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <sstream>
#include <thread>

#include "allocation/auction.hpp"
#include "distributed/dds_market.hpp"
#include "manifest/manifest.hpp"

namespace comutar::cli {

namespace {

// The tasks `comutar announce` auctions: the command line's one, or a file's.
Result<std::vector<TaskSpec>> announced_tasks(const AnnounceOptions& options, const std::string& me) {
  if (options.kind.empty() == options.tasks_file.empty()) {
    return Error(ErrorCode::kInvalidArgument, "give a task kind or --tasks FILE (one of them)");
  }
  std::vector<TaskSpec> tasks;
  if (!options.tasks_file.empty()) {
    if (!options.id.empty() || !options.params.empty()) {
      return Error(ErrorCode::kInvalidArgument, "--id and -p describe a task on the command line, not --tasks");
    }
    // The file's content is input, not the command line: its errors exit 1, not 2.
    auto file = load_tasks(options.tasks_file);
    if (!file.ok()) {
      std::string why;
      for (const auto& e : file.errors) why += "\n  " + e.to_string();
      return Error(ErrorCode::kFailedPrecondition, options.tasks_file.string() + " is not a valid tasks file:" + why);
    }
    for (const TaskEntry& e : *file.value) tasks.push_back(TaskSpec{e.id, e.kind, Parameters(e.params)});
    if (tasks.empty()) return Error(ErrorCode::kFailedPrecondition, options.tasks_file.string() + " has no tasks");
    return tasks;
  }
  std::map<std::string, ParamValue, std::less<>> values;
  for (const std::string& p : options.params) {
    COMUTAR_ASSIGN_OR_RETURN(auto assignment, parse_param_assignment(p));
    values[assignment.first] = std::move(assignment.second);
  }
  tasks.push_back(TaskSpec{options.id.empty() ? me : options.id, options.kind, Parameters(std::move(values))});
  return tasks;
}

}  // namespace

namespace {

// Robots first: an announcement nobody hears is not an auction. Discovery goes on: waits for
// `robots` robots, or else until none has appeared for a second (within the wait), then gives the
// auction topic's endpoints time to match.
Status wait_for_robots(DdsMarket& market, const DomainOptions& domain, std::size_t robots) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(domain.wait);
  while (market.live_robots().empty() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::ostringstream why;
  if (market.live_robots().empty()) {
    why << "no robot on domain " << domain.domain << " within " << domain.wait << " s";
    return Error(ErrorCode::kNotFound, why.str());
  }
  auto known = market.live_robots().size();
  auto settled = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= give_up || (robots > 0 ? known >= robots : now >= settled)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (const auto n = market.live_robots().size(); n != known) {
      known = n;
      settled = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    }
  }
  if (robots > 0 && known < robots) {
    why << known << " of " << robots << " robot(s) on domain " << domain.domain << " within " << domain.wait << " s";
    return Error(ErrorCode::kNotFound, why.str());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return {};
}

// One task's outcome; false when nobody won it.
bool print_outcome(const TaskSpec& task, const AuctionOutcome& out, bool alone, std::size_t robots, double ms) {
  std::cout << "task " << task.id << " (" << task.kind << ")";
  if (alone) {
    std::cout << " announced to " << robots << " robot(s); " << out.bids.size() << " bid(s), " << out.messages
              << " messages, " << ms << " ms";
  } else {
    std::cout << ": " << out.bids.size() << " bid(s)";
  }
  std::cout << "\n";
  for (const auto& b : out.bids) {
    std::cout << "  bid " << b.bidder << "/" << b.instance << " cost " << b.cost << (b.held ? "" : " (alternative)")
              << "\n";
  }
  for (const auto& r : out.refusals) std::cout << "  no bid: " << r << "\n";
  const std::string prefix = alone ? "" : "task " + task.id + ": ";
  if (!out.winner) {
    std::cout << prefix << "not allocated\n";
    return false;
  }
  std::cout << prefix << "won by " << out.winner->bidder << "/" << out.winner->instance << ", coalition";
  for (const auto& m : out.winner->coalition) std::cout << " " << m;
  std::cout << "\n";
  return true;
}

}  // namespace

int announce(const DomainOptions& domain, const AnnounceOptions& options) {
  // Under DDS Security the auctioneer is the certificate's name; its rounds are this process's.
  const std::string cli = "cli-" + std::to_string(::getpid());
  const auto name = name_on_market(domain, cli);
  if (!name) {
    std::cerr << "error: " << name.error().message() << "\n";
    return 1;
  }
  const std::string me = *name;
  auto tasks = announced_tasks(options, cli);
  if (!tasks) {  // the command line (2), or the tasks file it names (1)
    std::cerr << "error: " << tasks.error().message() << "\n";
    return tasks.error().code() == ErrorCode::kInvalidArgument ? 2 : 1;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-announce");
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  DdsMarketOptions mo;
  mo.bid_window = options.window;
  if (!domain.security.empty()) mo.round_prefix = "p" + std::to_string(::getpid()) + ".";
  DdsMarket market(**plane, me, nullptr, nullptr, {}, mo);
  if (Status found = wait_for_robots(market, domain, options.robots); !found.ok()) {
    std::cerr << "error: " << found.message() << "\n";
    return 1;
  }
  Auctioneer auctioneer(market);
  const auto t0 = std::chrono::steady_clock::now();
  auto outs = auctioneer.run_round(*tasks, 0.0);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!outs) {
    std::cerr << "error: " << outs.error().message() << "\n";
    return 1;
  }
  if (outs->size() > 1) {
    std::cout << outs->size() << " tasks in one joint round to " << market.live_robots().size() << " robot(s); "
              << outs->front().messages << " messages, " << ms << " ms\n";
  }
  bool all = true;
  for (std::size_t k = 0; k < outs->size(); ++k) {
    all = print_outcome((*tasks)[k], (*outs)[k], outs->size() == 1, market.live_robots().size(), ms) && all;
  }
  return all ? 0 : 1;  // "not allocated" is said above, per task
}

}  // namespace comutar::cli
