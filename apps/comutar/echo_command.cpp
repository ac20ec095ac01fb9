// `comutar echo`: a query broadcast, the first producer that answers connected, its samples printed.
#include "commands.hpp"

#include <atomic>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <thread>

#include "comutar/types.hpp"
#include "dataplane/query_service.hpp"

namespace comutar::cli {

namespace {

void print_sample(const Sample& s) {
  std::cout << std::fixed << std::setprecision(3) << "[" << s.stamp() << "] " << s.type() << " ";
  if (const auto* p = s.get<RobotPose>()) {
    std::cout << p->robot_id << " x=" << p->pose.x << " y=" << p->pose.y << " theta=" << p->pose.theta;
  } else if (const auto* r = s.get<RangeData>()) {
    float nearest = r->range_max;
    for (float v : r->ranges) {
      if (v >= r->range_min && v < nearest) nearest = v;
    }
    std::cout << r->ranges.size() << " ranges, nearest " << nearest << " m, origin (" << r->origin.x << ", "
              << r->origin.y << ")";
  } else if (const auto* b = s.get<BoxPose>()) {
    std::cout << b->box_id << " x=" << b->pose.x << " y=" << b->pose.y << " theta=" << b->pose.theta;
  } else if (const auto* o = s.get<Obstacles>()) {
    std::cout << o->obstacles.size() << " obstacles";
  }
  std::cout << std::defaultfloat << "\n" << std::flush;
}

}  // namespace

int echo(const DomainOptions& domain, const EchoOptions& options) {
  auto q = parse_query(options.query);
  if (!q) {
    std::cerr << "error: " << q.error().message() << "\n";
    return 1;
  }
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  auto plane = open_plane(domain, types, "comutar-echo");
  if (!plane) {
    std::cerr << "error: " << plane.error().message() << "\n";
    return 1;
  }
  QueryService service(**plane, types, "echo-" + std::to_string(::getpid()));
  auto answers = service.ask(*q, domain.wait, 1);
  if (!answers) {
    std::cerr << "error: " << answers.error().message() << "\n";
    return 1;
  }
  if (answers->empty()) {
    std::cerr << "error: no producer on domain " << domain.domain << " answered within " << domain.wait << " s\n";
    return 1;
  }
  const QueryAnswerMessage& a = answers->front();
  std::cout << "connected to " << a.producer << "/" << a.instance << " on " << a.topic << "\n" << std::flush;
  std::atomic<std::size_t> received{0};
  std::atomic<bool> lost{false};
  std::mutex out;
  ReaderEvents events;
  events.on_sample = [&](const Sample& s) {
    std::lock_guard<std::mutex> lock(out);
    if (options.count > 0 && received >= options.count) return;
    print_sample(s);
    ++received;
  };
  events.on_deadline_missed = [&] {
    std::lock_guard<std::mutex> lock(out);
    std::cout << "deadline missed: the producer is silent\n" << std::flush;
  };
  events.on_liveliness = [&](int alive) {
    if (alive == 0) lost = true;
  };
  auto connection = service.connect(*q, a, events);
  if (!connection) {
    std::cerr << "error: " << connection.error().message() << "\n";
    return 1;
  }
  // Until the count is reached, the query's duration ends, or the producer goes away.
  const double max_wait = q->instantaneous() ? domain.wait + 5.0 : q->duration + domain.wait;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_wait);
  while (std::chrono::steady_clock::now() < end) {
    if (options.count > 0 && received >= options.count) break;
    service.tick();
    if (!(*connection)->open() || lost) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (*connection)->close();
  std::cout << received << " sample(s)" << (lost ? ", producer lost" : "") << "\n";
  return received > 0 ? 0 : 1;
}

}  // namespace comutar::cli
