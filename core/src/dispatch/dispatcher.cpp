#include "dispatch/dispatcher.hpp"

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>

#include "dispatch/task_validation.hpp"
#include "model/format.hpp"
#include "model/names.hpp"

namespace comutar {

namespace {

using json = nlohmann::json;
constexpr std::size_t kRepliesKept = 4096;  // request ids answered, for a request sent again

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Dispatcher::Dispatcher(DataPlane& plane, std::unique_ptr<TaskStore> store, DispatcherOptions options, Clock clock)
    : plane_(plane), store_(std::move(store)), options_(std::move(options)), clock_(std::move(clock)) {
  epoch_ = store_->epoch();
  if (!clock_ && options_.sim_clock) clock_ = [this] { return sim_time_.load(); };
  if (!clock_) clock_ = [this] { return wall_seconds() - epoch_.load(); };
}

Result<std::unique_ptr<Dispatcher>> Dispatcher::open(DataPlane& plane, std::unique_ptr<TaskStore> store,
                                                     DispatcherOptions options, Clock clock) {
  // Rounds are named by this incarnation: robots keep the ids of rounds closed before a restart.
  options.market.round_prefix = "b" + std::to_string(store->boot()) + ".";
  std::unique_ptr<Dispatcher> d(new Dispatcher(plane, std::move(store), std::move(options), std::move(clock)));
  COMUTAR_ASSIGN_OR_RETURN(d->topics_, plane.tasks());
  d->market_ = std::make_unique<DdsMarket>(plane, d->options_.id, nullptr, nullptr, d->clock_, d->options_.market);
  d->auctioneer_ = std::make_unique<Auctioneer>(*d->market_);
  d->observer_ = std::make_unique<DdsTaskObserver>(*d->market_);
  COMUTAR_RETURN_IF_ERROR(d->restore());
  d->request_thread_ = std::thread([self = d.get()] { self->request_loop(); });
  // Each callback holds the guard while it runs: the destructor waits for it, and later ones
  // find the dispatcher gone.
  auto guarded = [guard = d->guard_](auto body) {
    return [guard, body](const auto& message) {
      MutexLock alive(guard->mutex);
      if (guard->alive) body(message);
    };
  };
  Dispatcher* self = d.get();
  d->topics_->on_request(guarded([self](const TaskRequestMessage& m) {
    MutexLock lock(self->mutex_);
    if (self->stopping_) return;
    self->requests_.push_back(m);
    self->requests_changed_.notify_one();
  }));
  d->topics_->on_beat(guarded([self](const DispatcherBeatMessage& b) {
    if (b.dispatcher == self->options_.id) return;
    MutexLock lock(self->mutex_);
    self->peers_[b.dispatcher] = Peer{b, std::chrono::steady_clock::now()};
  }));
  d->topics_->on_status(guarded([self](const TaskStatusMessage& s) {
    if (s.dispatcher == self->options_.id || self->active_) return;
    MutexLock lock(self->mutex_);
    self->followed_.push_back(s);
  }));
  if (d->options_.sim_clock) {
    COMUTAR_ASSIGN_OR_RETURN(d->clock_topic_, plane.clock());
    COMUTAR_RETURN_IF_ERROR(d->clock_topic_->on_time(guarded([self](double t) {
      if (t <= self->sim_time_.load()) return;
      self->sim_time_ = t;
      self->wake();
    })));
  }
  d->beat_thread_ = std::thread([self = d.get()] { self->beat_loop(); });
  return d;
}

Dispatcher::~Dispatcher() {
  {
    MutexLock lock(guard_->mutex);
    guard_->alive = false;
  }
  if (topics_ != nullptr) {
    topics_->on_request({});
    topics_->on_beat({});
    topics_->on_status({});
  }
  if (clock_topic_ != nullptr) (void)clock_topic_->on_time({});
  {
    MutexLock lock(mutex_);
    stopping_ = true;
  }
  requests_changed_.notify_all();
  stop_changed_.notify_all();
  if (request_thread_.joinable()) request_thread_.join();
  if (beat_thread_.joinable()) beat_thread_.join();
}

void Dispatcher::wake() {
  MutexLock lock(mutex_);
  woken_ = true;
  inbox_changed_.notify_all();
}

void Dispatcher::on_log(std::function<void(const std::string&)> callback) {
  MutexLock lock(mutex_);
  on_log_ = std::move(callback);
}

void Dispatcher::say(const std::string& line) {
  std::function<void(const std::string&)> cb;
  {
    MutexLock lock(mutex_);
    cb = on_log_;
  }
  if (cb) cb(line);
}

// The store's tasks back in the supervisor, each in the table; the steps' tail for each entry.
Status Dispatcher::restore() {
  supervisor_ = std::make_unique<TaskSupervisor>(*auctioneer_, *observer_, std::vector<TaskEntry>{}, options_.supervision);
  history_.clear();
  COMUTAR_ASSIGN_OR_RETURN(std::vector<TaskRecord> records, store_->tasks());
  COMUTAR_ASSIGN_OR_RETURN(std::vector<StoredTransition> steps, store_->transitions());
  for (const StoredTransition& s : steps) {
    add_step(s.event.task_id, {s.event.t, s.event.what, s.state, s.event.detail});
  }
  for (TaskRecord& r : records) {
    const std::string id = r.spec.id;
    COMUTAR_RETURN_IF_ERROR(supervisor_->restore(std::move(r)));
    changed_.push_back(id);
  }
  supervisor_->on_event([this](const TaskRecord& r, const TaskEvent& e) { step(r, e); });
  supervisor_->on_auction([this](const TaskRecord& r, const AuctionOutcome& out, Time t) {
    MutexLock lock(mutex_);
    auctions_.push_back({t, r.spec.id, r.spec.kind, out});
    while (auctions_.size() > kAuctionsKept) auctions_.pop_front();
  });
  MutexLock lock(mutex_);
  for (const TaskRecord& r : supervisor_->records()) {
    if (table_.count(r.spec.id) == 0) table_order_.push_back(r.spec.id);
    table_[r.spec.id] = status_of(r);
  }
  return {};
}

TaskStatusMessage Dispatcher::status_of(const TaskRecord& r) const {
  TaskStatusMessage s;
  s.task_id = r.spec.id;
  s.kind = r.spec.kind;
  s.params_json = params_to_json(r.spec.params);
  s.at = r.inserted;
  s.submitted = r.submitted;
  s.state = state_name(r.state);
  if (r.holder) {
    s.lead = r.holder->bidder + "/" + r.holder->instance;
    s.coalition = r.holder->coalition;
    s.round = r.holder->round;
    s.cost = r.holder->cost;
  }
  s.progress = r.completed_at ? 1.0 : r.progress;
  s.allocations = static_cast<std::uint32_t>(r.allocations);
  s.gave_up.assign(r.gave_up.begin(), r.gave_up.end());
  s.reason = r.reason;
  s.dispatcher = options_.id;
  if (auto it = history_.find(r.spec.id); it != history_.end()) {
    s.history.assign(it->second.begin(), it->second.end());
    if (!s.history.empty()) s.updated = s.history.back().t;
  }
  return s;
}

// A supervisor event: stored first (run stops when it cannot be), then shown in the table.
void Dispatcher::step(const TaskRecord& record, const TaskEvent& event) {
  if (event.what == "submitted") return;  // stored by the request thread before it was acknowledged
  if (!failed_.ok()) return;
  if (Status s = store_->write(record, event); !s.ok()) {
    failed_ = s;
    return;
  }
  add_step(record.spec.id, {event.t, event.what, state_name(record.state), event.detail});
  changed_.push_back(record.spec.id);
  if (options_.log_steps) say("t=" + format_fixed(event.t) + " task " + event.task_id + " " + event.what +
      (event.detail.empty() ? "" : ": " + event.detail));
}

void Dispatcher::publish_changed() {
  std::sort(changed_.begin(), changed_.end());
  changed_.erase(std::unique(changed_.begin(), changed_.end()), changed_.end());
  for (const std::string& id : changed_) {
    const TaskRecord* r = supervisor_->find(id);
    if (r == nullptr) continue;
    TaskStatusMessage s = status_of(*r);
    if (!active_) continue;
    if (Status p = topics_->publish(s); !p.ok()) say("error: " + p.message());
    MutexLock lock(mutex_);
    if (table_.count(id) == 0) table_order_.push_back(id);
    table_[id] = std::move(s);
  }
  changed_.clear();
}

// What the request thread stored, into the supervisor; cancellations done and answered.
void Dispatcher::take_inbox() {
  std::deque<Submitted> entries;
  std::deque<Cancel> cancels;
  {
    MutexLock lock(mutex_);
    entries.swap(submitted_);
    cancels.swap(cancels_);
  }
  const double t = now();
  for (const Submitted& e : entries) {
    if (Status s = supervisor_->add(e.entry, e.t); !s.ok()) say("error: " + s.message());
    add_step(e.entry.id, {e.t, "submitted", "pending", e.entry.kind});
    changed_.push_back(e.entry.id);
  }
  for (Cancel& c : cancels) {
    TaskReplyMessage reply = reply_to(c.request);
    reply.task_id = c.request.task_id;
    Status s = supervisor_->cancel(c.request.task_id, t, "cancelled by " + c.request.requester);
    reply.accepted = s.ok() && failed_.ok();
    if (!s.ok()) reply.error = s.message();
    if (!failed_.ok()) reply.error = "the dispatcher cannot store: " + failed_.message();
    c.reply(reply);
  }
}

Status Dispatcher::run(const std::atomic<bool>& stop) {
  using SteadyClock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(options_.period));
  const auto started = SteadyClock::now();
  if (!supervisor_->records().empty()) {
    say("resumed " + std::to_string(supervisor_->records().size()) + " task(s) from " + store_->file().string());
  }
  auto next = SteadyClock::now();
  auto next_reconcile = next;
  while (!stop) {
    const double waited = std::chrono::duration<double>(SteadyClock::now() - started).count();
    (void)decide_role(waited);
    take_inbox();
    if (!active_) {
      follow();
    } else {
      if (!supervising_ && settled(waited)) {
        supervising_ = true;
        const ExpectedRobots expected = expected_robots();
        const std::string after = " after " + format_fixed(waited, 1) + " s: ";
        say("t=" + format_fixed(now()) + " supervising " + std::to_string(market_->live_robots().size()) + " robot(s)" +
            (expected.unheard.empty() ? "" : "; expected and not heard" + after + join_names(expected.unheard)) +
            (expected.unmatched.empty() ? ""
                                        : "; present but not matched on every auction topic" + after +
                                              join_names(expected.unmatched)));
      }
      if (supervising_ && SteadyClock::now() >= next_reconcile) {
        reconcile();
        next_reconcile = SteadyClock::now() + std::chrono::seconds(1);
      }
      if (supervising_) {
        for (const std::string& line : supervisor_->tick(now())) say(line);
      }
      publish_changed();
    }
    if (!failed_.ok()) return Error(failed_.error().code(), "stopped: a step could not be stored: " + failed_.message());
    // The next tick one period after the last, never further than a period from now: ticks
    // taken early (a submission, the clock moving on) do not push it away.
    const auto now_steady = SteadyClock::now();
    next = std::min(std::max(next + period, now_steady), now_steady + period);
    MutexLock lock(mutex_);
    (void)lock.wait_until(inbox_changed_, next, [&] {
      mutex_.assert_held();
      return !submitted_.empty() || !cancels_.empty() || woken_;
    });
    woken_ = false;
  }
  return {};
}

TaskReplyMessage Dispatcher::reply_to(const TaskRequestMessage& request) const {
  TaskReplyMessage r;
  r.recipient = request.requester;
  r.dispatcher = options_.id;
  r.request_id = request.request_id;
  r.now = now();
  return r;
}

void Dispatcher::handle(const TaskRequestMessage& request, Reply reply) {
  if (!active_) {
    TaskReplyMessage r = reply_to(request);
    std::string active;
    {
      MutexLock lock(mutex_);
      for (const auto& [name, peer] : peers_) {
        if (peer.beat.active) active = name;
      }
    }
    r.error = "standby: " + options_.id + " follows " + (active.empty() ? "no active dispatcher yet" : active);
    reply(r);
    return;
  }
  {
    MutexLock lock(mutex_);
    if (auto it = answered_.find(request.request_id); it != answered_.end() && !request.request_id.empty()) {
      TaskReplyMessage again = it->second;  // a request sent again (its reply was lost): the same answer
      lock.unlock();
      reply(again);
      return;
    }
  }
  if (request.op == TaskOp::kCancel) {
    MutexLock lock(mutex_);
    cancels_.push_back({request, [this, reply, id = request.request_id](const TaskReplyMessage& r) {
                          remember(id, r);
                          reply(r);
                        }});
    inbox_changed_.notify_one();
    return;
  }
  TaskReplyMessage r = reply_to(request);
  if (request.op == TaskOp::kList) {
    r.accepted = true;
    r.tasks = static_cast<std::uint32_t>(store_->count());
  } else {
    r = submit(request);
  }
  remember(request.request_id, r);
  reply(r);
}

void Dispatcher::remember(const std::string& request_id, const TaskReplyMessage& reply) {
  MutexLock lock(mutex_);
  if (answered_.insert_or_assign(request_id, reply).second) answered_order_.push_back(request_id);
  while (answered_order_.size() > kRepliesKept) {
    answered_.erase(answered_order_.front());
    answered_order_.pop_front();
  }
}

void Dispatcher::add_step(const std::string& task_id, TaskStatusMessage::Step step) {
  auto& h = history_[task_id];
  h.push_back(std::move(step));
  if (h.size() > options_.history) h.pop_front();
}

// The request as a scenario's task entry: one parser for every way in.
Result<TaskEntry> Dispatcher::entry_of(const TaskRequestMessage& request) {
  json params = json::parse(request.params_json.empty() ? "{}" : request.params_json, nullptr, false);
  if (params.is_discarded()) return Error(ErrorCode::kInvalidArgument, "/params: not valid JSON");
  json entry{{"kind", request.kind}, {"params", params}};
  if (!request.task_id.empty()) entry["id"] = request.task_id;
  if (request.at != 0.0) entry["at"] = request.at;
  auto parsed = parse_task_entry(entry.dump(), false);
  if (!parsed.ok()) {
    return Error(ErrorCode::kInvalidArgument, issues_on_one_line(parsed.errors));
  }
  return *parsed.value;
}

bool Dispatcher::same_as_stored(const TaskEntry& entry) const {
  auto stored = store_->tasks();
  if (!stored) return false;
  const Parameters params(entry.params);
  return std::any_of(stored->begin(), stored->end(), [&](const TaskRecord& r) {
    return r.spec.id == entry.id && r.spec.kind == entry.kind && r.spec.params.values() == params.values();
  });
}

// Checked, named, stored, then acknowledged; `run` adds it to the supervisor.
TaskReplyMessage Dispatcher::submit(const TaskRequestMessage& request) {
  TaskReplyMessage r = reply_to(request);
  auto entry = entry_of(request);
  if (!entry) {
    r.error = entry.error().message();
    return r;
  }
  std::string problems;
  for (const std::string& p : check_task(*entry, plane_.robots())) problems += (problems.empty() ? "" : "; ") + p;
  if (!problems.empty()) {
    r.error = problems;
    return r;
  }
  MutexLock one(submit_mutex_);
  if (entry->id.empty()) {
    MutexLock lock(mutex_);
    do {
      entry->id = "task-" + std::to_string(next_id_++);
    } while (store_->contains(entry->id));
  } else if (store_->contains(entry->id)) {
    // The same submission again (a retry whose first reply was late or lost) is stored already:
    // it is acknowledged as it was. A different task under a taken id is refused.
    if (same_as_stored(*entry)) {
      r.accepted = true;
      r.task_id = entry->id;
      return r;
    }
    r.error = "/id: task " + entry->id + " exists already";
    return r;
  }
  TaskRecord record;
  record.spec = TaskSpec{entry->id, entry->kind, Parameters(entry->params)};
  record.inserted = std::max(entry->at, r.now);
  record.submitted = r.now;
  entry->at = record.inserted;
  if (Status s = store_->write(record, TaskEvent{entry->id, r.now, "submitted", entry->kind}); !s.ok()) {
    r.error = "not stored: " + s.message();
    return r;
  }
  r.accepted = true;
  r.task_id = entry->id;
  if (options_.log_steps) say("t=" + format_fixed(r.now) + " task " + entry->id + " submitted by " + request.requester + " (" + entry->kind + ")");
  MutexLock lock(mutex_);
  submitted_.push_back({*entry, r.now});
  inbox_changed_.notify_one();
  return r;
}

void Dispatcher::request_loop() {
  for (;;) {
    TaskRequestMessage m;
    {
      MutexLock lock(mutex_);
      lock.wait(requests_changed_, [&] {
        mutex_.assert_held();
        return stopping_ || !requests_.empty();
      });
      if (stopping_) return;
      m = std::move(requests_.front());
      requests_.pop_front();
    }
    if (!active_) continue;  // the active one answers; a client sends again until it does
    handle(m, [this](const TaskReplyMessage& r) {
      if (Status s = topics_->send_reply(r); !s.ok()) say("error: " + s.message());
    });
  }
}

std::vector<TaskStatusMessage> Dispatcher::table() const {
  MutexLock lock(mutex_);
  std::vector<TaskStatusMessage> out;
  for (const std::string& id : table_order_) out.push_back(table_.at(id));
  return out;
}

std::vector<AuctionRecord> Dispatcher::auctions() const {
  MutexLock lock(mutex_);
  return {auctions_.begin(), auctions_.end()};
}

std::optional<TaskStatusMessage> Dispatcher::status(const std::string& task_id) const {
  MutexLock lock(mutex_);
  auto it = table_.find(task_id);
  if (it == table_.end()) return std::nullopt;
  return it->second;
}

}  // namespace comutar
