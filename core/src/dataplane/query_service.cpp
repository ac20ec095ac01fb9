#include "dataplane/query_service.hpp"
#include "model/format.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

namespace comutar {

Connection::Connection(std::unique_ptr<SampleReader> reader, ConnectionQos qos, double opened_at,
                       QueryAnswerMessage answer)
    : reader_(std::move(reader)), qos_(std::move(qos)), opened_at_(opened_at), answer_(std::move(answer)) {}

bool Connection::open() const {
  MutexLock lock(mutex_);
  return reader_ != nullptr;
}

bool Connection::expired(double now) const {
  if (qos_.lifetime <= 0.0) return got_sample_.load();
  return now >= opened_at_ + qos_.lifetime;
}

void Connection::close() {
  std::unique_ptr<SampleReader> r;
  {
    MutexLock lock(mutex_);
    r = std::move(reader_);
  }
  // Destroyed outside the lock: deleting a reader waits for its listener to return.
}

std::size_t Connection::matched_writers() const {
  MutexLock lock(mutex_);
  return reader_ ? reader_->matched_writers() : 0;
}

QueryService::QueryService(DataPlane& plane, const InformationTypeRegistry& types, std::string robot_id, Clock clock)
    : plane_(plane), types_(types), robot_id_(std::move(robot_id)), clock_(std::move(clock)) {
  if (!clock_) {
    const auto start = std::chrono::steady_clock::now();
    clock_ = [start] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  }
  // Callbacks run on DDS threads, the query's and the answer's at once (each takes mutex_), and
  // on the writing thread for our own messages (answering our own query, intra-process).
  plane_.on_query([this](const QueryRequestMessage& r) { handle_query(r); });
  plane_.on_answer([this](const QueryAnswerMessage& a) { handle_answer(a); });
}

QueryService::~QueryService() {
  // Each returns once its callback runs nowhere (DataPlane's setters wait for it).
  plane_.on_query({});
  plane_.on_answer({});
  MutexLock lock(mutex_);
  for (auto& weak : connections_) {
    if (auto c = weak.lock()) c->close();
  }
}

Status QueryService::publish(const std::string& instance, const std::string& port,
                             std::shared_ptr<SensorDatabase> database) {
  if (!database) return Error(ErrorCode::kInvalidArgument, "no database to publish");
  const DatabaseMetadata& m = database->metadata();
  auto writer = plane_.create_writer(output_topic(robot_id_, instance, port), m.type,
                                     derive_writer_qos(database->depth(), database->window(), m.rate_hz));
  if (!writer) return writer.error();
  MutexLock lock(mutex_);
  published_.push_back({instance, port, std::move(database), std::move(*writer)});
  return {};
}

Status QueryService::feed(const std::string& instance, const std::string& port, Record record) {
  MutexLock lock(mutex_);
  for (auto& p : published_) {
    if (p.instance != instance || p.port != port) continue;
    COMUTAR_RETURN_IF_ERROR(p.database->insert(record, clock_()));
    return p.writer->write(record.sample);
  }
  return Error(ErrorCode::kNotFound, instance + "/" + port + " is not published");
}

void QueryService::handle_query(const QueryRequestMessage& request) {
  {
    MutexLock lock(mutex_);
    if (request.consumer == robot_id_ && published_.empty()) return;  // our own broadcast, nothing to offer
    // A repeat of a query we already found malformed is not counted again.
    if (std::find(malformed_ids_.begin(), malformed_ids_.end(), request.query_id) != malformed_ids_.end()) return;
  }
  auto q = parse_query(request.query);
  Status valid = q ? q->validate(types_) : q.status();
  if (!valid.ok()) {
    // A peer's malformed or unknown query: nobody here can serve it; say so in the log only.
    {
      MutexLock lock(mutex_);
      malformed_ids_.push_back(request.query_id);
      if (malformed_ids_.size() > 1000) malformed_ids_.pop_front();
    }
    ++malformed_;
    spdlog::warn("[{}] ignoring query {} from {}: {}", robot_id_, clipped(request.query_id, 80), clipped(request.consumer, 80),
                 clipped(valid.message()));
    return;
  }
  std::vector<QueryAnswerMessage> answers;
  {
    MutexLock lock(mutex_);
    const double t = clock_();
    for (const auto& p : published_) {
      if (!p.database->can_serve(*q, t).ok()) continue;
      const DatabaseMetadata& m = p.database->metadata();
      answers.push_back({request.query_id, robot_id_, p.instance, p.writer->topic(), m.type, true, "", m.rate_hz,
                         q->bandwidth_mbps(types_.find(m.type)->nominal_sample_bytes)});
    }
  }
  for (const auto& a : answers) (void)plane_.send_answer(a);
}

void QueryService::handle_answer(const QueryAnswerMessage& answer) {
  MutexLock lock(mutex_);
  auto it = pending_.find(answer.query_id);
  if (it == pending_.end()) return;  // not ours, or its deadline passed
  if (!answer.accepted) return;
  // Producers answer every repeat of a query (an answer sent before our reader matched is lost):
  // keep one answer per producer database.
  const bool seen = std::any_of(it->second.begin(), it->second.end(), [&](const QueryAnswerMessage& a) {
    return a.producer == answer.producer && a.instance == answer.instance && a.topic == answer.topic;
  });
  if (!seen) it->second.push_back(answer);
  answers_changed_.notify_all();
}

Result<std::vector<QueryAnswerMessage>> QueryService::ask(const Query& query, double timeout, std::size_t enough) {
  COMUTAR_RETURN_IF_ERROR(query.validate(types_));
  if (!(timeout > 0.0)) return Error(ErrorCode::kInvalidArgument, "a query needs a positive answer deadline");
  const std::string id = robot_id_ + "/" + std::to_string(next_query_++);
  const QueryRequestMessage request{id, robot_id_, query.to_string(), timeout};
  const std::chrono::steady_clock::time_point deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout));
  MutexLock lock(mutex_);
  pending_[id];
  // The query topic is volatile: a producer whose reader has not matched yet would miss a single
  // broadcast, so the query is repeated until the deadline. Producers answer each id once.
  while (pending_[id].size() < enough) {
    lock.unlock();
    Status sent = plane_.send_query(request);
    lock.lock();
    if (!sent.ok()) {
      pending_.erase(id);
      return sent.error();
    }
    const std::chrono::steady_clock::time_point next =
        std::min(deadline, std::chrono::steady_clock::now() +
                               std::chrono::duration_cast<std::chrono::steady_clock::duration>(kQueryRepeat));
    lock.wait_until(answers_changed_, next, [&] {
      mutex_.assert_held();
      return pending_[id].size() >= enough;
    });
    if (std::chrono::steady_clock::now() >= deadline) break;
  }
  std::vector<QueryAnswerMessage> out = std::move(pending_[id]);
  pending_.erase(id);  // answers after the deadline are dropped in handle_answer
  return out;
}

Result<std::shared_ptr<Connection>> QueryService::connect(const Query& query, const QueryAnswerMessage& answer,
                                                          ReaderEvents events, bool latest_only) {
  COMUTAR_RETURN_IF_ERROR(query.validate(types_));
  if (answer.type_name != query.type) {
    return Error(ErrorCode::kInvalidArgument, "answer carries " + answer.type_name + ", the query asks for " + query.type);
  }
  const InformationType* type = types_.find(answer.type_name);
  ConnectionQos qos = derive_reader_qos(query, *type, answer.rate_hz);
  if (latest_only) {
    qos.reliability = Reliability::kBestEffort;
    qos.durability = Durability::kVolatile;
    qos.history_depth = 1;
  }
  const double opened = clock_();
  auto holder = std::make_shared<std::weak_ptr<Connection>>();
  auto user = std::move(events.on_sample);
  // Past its duration a connection delivers nothing, even before tick() closes it.
  events.on_sample = [holder, user, this](const Sample& s) {
    auto c = holder->lock();
    if (!c || c->expired(clock_())) return;
    c->got_sample_ = true;
    if (user) user(s);
  };
  COMUTAR_ASSIGN_OR_RETURN(auto reader, plane_.create_reader(answer.topic, answer.type_name, qos, std::move(events)));
  auto connection = std::make_shared<Connection>(std::move(reader), qos, opened, answer);
  *holder = connection;
  MutexLock lock(mutex_);
  connections_.push_back(connection);
  return connection;
}

std::size_t QueryService::tick() {
  std::vector<std::shared_ptr<Connection>> to_close;
  {
    MutexLock lock(mutex_);
    const double t = clock_();
    for (auto it = connections_.begin(); it != connections_.end();) {
      auto c = it->lock();
      if (!c || !c->open()) {
        it = connections_.erase(it);
      } else if (c->expired(t)) {
        to_close.push_back(c);
        it = connections_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (auto& c : to_close) c->close();
  return to_close.size();
}

}  // namespace comutar
