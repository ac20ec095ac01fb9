// Sample latency and throughput through a comutar sensor-database connection (QueryService
// feed -> DDS -> connection callback) against raw Fast DDS publish/subscribe of the same type
// with the same QoS, in the same layout (two participants in one process), in one run.
// Also: the cost of hosting robots as one participant each (the embedded mode's choice).
// With --security 1, also the comutar connection under DDS Security (a robot's and a
// monitor's certificates issued into a temporary folder), and its ratio to the same without.
//   data_plane_latency [--samples N] [--rounds R] [--rate HZ] [--domain D] [--security 0|1]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "comutar/msg/RobotPosePubSubTypes.h"
#include "comutar/types.hpp"
#include "dataplane/query_service.hpp"
#include "distributed/robot_node.hpp"
#include "security/pki.hpp"

namespace {

using namespace comutar;
using Clock = std::chrono::steady_clock;
namespace fdds = eprosima::fastdds::dds;

double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Stats {
  double send_us = 0;  // median time inside the publishing call
  double p50_us = 0, p99_us = 0;
  std::size_t received = 0;
  double throughput = 0;  // samples/s received when publishing back to back
};

Stats summarize(std::vector<double> lat, std::size_t received, double throughput) {
  Stats s;
  s.received = received;
  s.throughput = throughput;
  if (lat.empty()) return s;
  std::sort(lat.begin(), lat.end());
  s.p50_us = lat[lat.size() / 2] * 1e6;
  s.p99_us = lat[std::min(lat.size() - 1, lat.size() * 99 / 100)] * 1e6;
  return s;
}

struct Recorder {
  std::mutex m;
  std::vector<double> latencies;
  std::atomic<std::size_t> count{0};
  void add(double stamp) {
    const double l = now_s() - stamp;
    std::lock_guard<std::mutex> lock(m);
    latencies.push_back(l);
    ++count;
  }
};

// Publishes n samples at `rate`; returns the median time spent inside `publish`, in us.
template <class Fn>
double paced(std::size_t n, double rate, Fn&& publish) {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  auto next = Clock::now();
  std::vector<double> send;
  send.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    publish(i);
    send.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::sort(send.begin(), send.end());
  return send.empty() ? 0.0 : send[send.size() / 2];
}

// Paced samples for latency, then back to back for 0.5 s for throughput.
template <class Fn>
Stats measure(Recorder& rec, std::size_t n, double rate, Fn&& publish) {
  const double send_us = paced(n, rate, publish);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::vector<double> lat;
  {
    std::lock_guard<std::mutex> lock(rec.m);
    lat = rec.latencies;
  }
  const std::size_t got = rec.count;
  const auto t0 = Clock::now();
  std::size_t i = 0;
  while (Clock::now() - t0 < std::chrono::milliseconds(500)) publish(i++);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double tput = static_cast<double>(rec.count - got) / 0.5;
  Stats out = summarize(lat, got, tput);
  out.send_us = send_us;
  return out;
}

// ---- comutar: a query connection to a published sensor database ----
// `security`: the folder of the identities "prod" (a robot) and "cons" (a monitor); empty: off.
Stats run_comutar(int domain, std::size_t n, double rate, const std::string& security = {}) {
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  DataPlaneOptions o;
  o.domain_id = domain;
  if (!security.empty()) o.security = security + "/prod";
  auto pp = DataPlane::create(o, types).value();
  if (!security.empty()) o.security = security + "/cons";
  auto cp = DataPlane::create(o, types).value();
  QueryService producer(*pp, types, "prod", now_s);
  QueryService consumer(*cp, types, "cons", now_s);
  auto db = std::make_shared<SensorDatabase>(DatabaseMetadata{"robot-pose", {"prod"}, std::nullopt, rate, 0.0}, 100, 10.0);
  (void)producer.publish("localize", "pose", db);
  const Query q = parse_query("ROBOT_POSE,ANY,[0:-1s],ANY," + std::to_string(static_cast<int>(rate)) + "Hz,ANY,1h").value();
  auto answers = consumer.ask(q, 10.0, 1).value();
  Recorder rec;
  ReaderEvents ev;
  ev.on_sample = [&](const Sample& s) { rec.add(s.stamp()); };
  auto c = consumer.connect(q, answers.front(), ev).value();
  while (c->matched_writers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // time only after matching
  auto publish = [&](std::size_t i) {
    RobotPose p;
    p.robot_id = "prod";
    p.pose.x = static_cast<double>(i);
    p.stamp = now_s();
    (void)producer.feed("localize", "pose", record_of(Sample::of(p, p.stamp), "prod"));
  };
  Stats out = measure(rec, n, rate, publish);
  c->close();
  return out;
}

// ---- raw Fast DDS, same type and QoS ----
struct RawListener : fdds::DataReaderListener {
  Recorder* rec = nullptr;
  void on_data_available(fdds::DataReader* r) override {
    comutar::msg::RobotPose m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) rec->add(m.stamp().sec() + m.stamp().nanosec() * 1e-9);
    }
  }
};

Stats run_raw(int domain, std::size_t n, double rate) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* pp = f->create_participant(domain, f->get_default_participant_qos());
  fdds::DomainParticipant* cp = f->create_participant(domain, f->get_default_participant_qos());
  if (pp == nullptr || cp == nullptr) {
    std::fprintf(stderr, "cannot create participants on domain %d\n", domain);
    std::exit(1);
  }
  fdds::TypeSupport t1(new comutar::msg::RobotPosePubSubType());
  fdds::TypeSupport t2(new comutar::msg::RobotPosePubSubType());
  for (auto* t : {&t1, &t2}) {
    (*t)->auto_fill_type_information(false);
    (*t)->auto_fill_type_object(false);
  }
  t1.register_type(pp);
  t2.register_type(cp);
  fdds::Topic* tp = pp->create_topic("rt/raw/pose", t1.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* tc = cp->create_topic("rt/raw/pose", t2.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = pp->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = cp->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  // The QoS comutar derives for this database and query (docs/qos.md).
  const ConnectionQos wq_c = derive_writer_qos(100, 10.0, rate);
  fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = static_cast<int32_t>(wq_c.history_depth);
  wq.lifespan().duration = eprosima::fastrtps::Duration_t(static_cast<long double>(*wq_c.lifespan));
  wq.deadline().period = eprosima::fastrtps::Duration_t(static_cast<long double>(*wq_c.deadline));
  fdds::DataWriter* w = pub->create_datawriter(tp, wq);
  const Query q = parse_query("ROBOT_POSE,ANY,[0:-1s],ANY," + std::to_string(static_cast<int>(rate)) + "Hz,ANY,1h").value();
  const ConnectionQos rq_c = derive_reader_qos(q, *InformationTypeRegistry::with_builtins().find("robot-pose"), rate);
  fdds::DataReaderQos rq = sub->get_default_datareader_qos();
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = static_cast<int32_t>(rq_c.history_depth);
  rq.deadline().period = eprosima::fastrtps::Duration_t(static_cast<long double>(*rq_c.deadline));
  Recorder rec;
  RawListener listener;
  listener.rec = &rec;
  fdds::DataReader* r = sub->create_datareader(tc, rq, &listener);
  fdds::SubscriptionMatchedStatus st;
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    r->get_subscription_matched_status(st);
  } while (st.current_count == 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto publish = [&](std::size_t i) {
    comutar::msg::RobotPose m;
    m.robot_id("prod");
    m.x(static_cast<double>(i));
    const double t = now_s();
    m.stamp().sec(static_cast<int32_t>(t));
    m.stamp().nanosec(static_cast<uint32_t>((t - static_cast<int32_t>(t)) * 1e9));
    w->write(&m);
  };
  Stats out = measure(rec, n, rate, publish);
  r->set_listener(nullptr);
  pp->delete_contained_entities();
  cp->delete_contained_entities();
  f->delete_participant(pp);
  f->delete_participant(cp);
  return out;
}

long rss_kb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "VmRSS:", 6) == 0) kb = std::strtol(line + 6, nullptr, 10);
  }
  std::fclose(f);
  return kb;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t samples = 2000;
  int rounds = 3;
  double rate = 1000;
  int domain = 90;
  bool secure = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--security")) secure = std::atoi(argv[i + 1]) != 0;
    if (!std::strcmp(argv[i], "--samples")) samples = std::stoul(argv[i + 1]);
    if (!std::strcmp(argv[i], "--rounds")) rounds = std::stoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--rate")) rate = std::stod(argv[i + 1]);
    if (!std::strcmp(argv[i], "--domain")) domain = std::stoi(argv[i + 1]);
  }
  if (domain < 0 || domain > 231 || samples == 0 || rounds < 1 || !(rate > 0)) {
    std::fprintf(stderr, "usage: data_plane_latency [--samples N>0] [--rounds R>0] [--rate HZ>0] [--domain 0..231]\n");
    return 2;
  }
  std::printf("robot-pose samples at %.0f Hz, %zu per round, %d rounds, two participants in one process\n", rate,
              samples, rounds);
  std::printf("%-8s %-8s %10s %10s %10s %10s %14s\n", "round", "path", "send (us)", "p50 (us)", "p99 (us)", "received",
              "tput (1/s)");
  std::string security_dir;
  if (secure) {
    security_dir = "/tmp/comutar_bench_dp_security_" + std::to_string(::getpid());
    security::InitOptions io{security_dir, {{"prod", security::Role::kRobot}, {"cons", security::Role::kMonitor}}, 1};
    if (Status s = security::init_security(io); !s) {
      std::fprintf(stderr, "cannot issue the identities: %s\n", s.message().c_str());
      return 1;
    }
  }
  std::vector<double> ratio50, ratio99, ratio_tput, sec50, sec99, sec_tput;
  for (int r = 0; r < rounds; ++r) {
    // Alternate the order so that neither path always runs on a warmer machine.
    Stats raw, ours;
    if (r % 2 == 0) {
      raw = run_raw(domain, samples, rate);
      ours = run_comutar(domain, samples, rate);
    } else {
      ours = run_comutar(domain, samples, rate);
      raw = run_raw(domain, samples, rate);
    }
    std::printf("%-8d %-8s %10.1f %10.1f %10.1f %10zu %14.0f\n", r, "raw", raw.send_us, raw.p50_us, raw.p99_us,
                raw.received, raw.throughput);
    std::printf("%-8d %-8s %10.1f %10.1f %10.1f %10zu %14.0f\n", r, "comutar", ours.send_us, ours.p50_us, ours.p99_us,
                ours.received, ours.throughput);
    if (raw.p50_us > 0) ratio50.push_back(ours.p50_us / raw.p50_us);
    if (raw.p99_us > 0) ratio99.push_back(ours.p99_us / raw.p99_us);
    if (raw.throughput > 0) ratio_tput.push_back(ours.throughput / raw.throughput);
    if (!secure) continue;
    const Stats sec = run_comutar(domain, samples, rate, security_dir);
    std::printf("%-8d %-8s %10.1f %10.1f %10.1f %10zu %14.0f\n", r, "secured", sec.send_us, sec.p50_us, sec.p99_us,
                sec.received, sec.throughput);
    if (ours.p50_us > 0) sec50.push_back(sec.p50_us / ours.p50_us);
    if (ours.p99_us > 0) sec99.push_back(sec.p99_us / ours.p99_us);
    if (ours.throughput > 0) sec_tput.push_back(sec.throughput / ours.throughput);
  }
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("median ratio comutar/raw: p50 %.2fx, p99 %.2fx, throughput %.2fx\n", median(ratio50), median(ratio99),
              median(ratio_tput));
  if (secure) {
    std::printf("median ratio secured/comutar (DDS Security on/off): p50 %.2fx, p99 %.2fx, throughput %.2fx\n",
                median(sec50), median(sec99), median(sec_tput));
  }

  // The embedded mode's choice: one participant per robot. What does a participant cost?
  const InformationTypeRegistry types = InformationTypeRegistry::with_builtins();
  for (auto transport : {DataPlaneOptions::Transport::kDefault}) {
    const int n = 10;
    const long before = rss_kb();
    const auto t0 = Clock::now();
    std::vector<std::unique_ptr<DataPlane>> planes;
    for (int i = 0; i < n; ++i) {
      DataPlaneOptions o;
      o.domain_id = domain + 1;
      o.transport = transport;
      planes.push_back(DataPlane::create(o, types).value());
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    std::printf("%d participants (%s transport): %.1f ms each to create, RSS +%ld kB each\n", n,
                transport == DataPlaneOptions::Transport::kDefault ? "default UDP+SHM" : "UDP-only", ms / n,
                (rss_kb() - before) / n);
  }
  return 0;
}
