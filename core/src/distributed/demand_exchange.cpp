#include "distributed/demand_exchange.hpp"

#include <chrono>

#include "model/format.hpp"

namespace comutar {
namespace {

bool same_value(const ResourceValue& a, const ResourceValue& b) {
  if (a.index() != b.index()) return false;
  if (const double* x = std::get_if<double>(&a)) return *x == std::get<double>(b);
  if (const Region* r = std::get_if<Region>(&a)) {
    const Region& s = std::get<Region>(b);
    if (r->is_nowhere() != s.is_nowhere() || r->bounds() != s.bounds()) return false;
    const auto& d = r->keep_out_discs();
    const auto& e = s.keep_out_discs();
    return std::equal(d.begin(), d.end(), e.begin(), e.end(), [](const Disc& p, const Disc& q) {
      return p.x == q.x && p.y == q.y && p.radius == q.radius;
    });
  }
  return false;  // plugin-defined values never travel
}

bool same_values(const std::vector<DemandMessage::Value>& a, const std::vector<DemandMessage::Value>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const auto& x, const auto& y) {
    return x.holder == y.holder && x.resource == y.resource && x.kind == y.kind && same_value(x.value, y.value);
  });
}

// φ(t) of each demand, in the form that travels; an error names the demand that cannot.
Result<std::vector<DemandMessage::Value>> values_of(const std::vector<Demand>& demands, const std::string& owner,
                                                    Time t) {
  std::vector<DemandMessage::Value> out;
  for (const Demand& d : demands) {
    const std::string where = d.holder + " on " + d.resource + "@" + owner;
    ResourceValue v;
    try {
      v = d.phi(t);
    } catch (const std::exception& e) {
      return Error(ErrorCode::kPluginError, "φ of " + where + " threw: " + e.what());
    } catch (...) {
      return Error(ErrorCode::kPluginError, "φ of " + where + " threw");
    }
    if (std::holds_alternative<std::shared_ptr<const CustomResourceValue>>(v)) {
      return Error(ErrorCode::kInvalidArgument,
                   where + ": a plugin-defined " + d.phi.kind() + " value cannot travel to another robot");
    }
    out.push_back({d.holder, d.resource, d.phi.kind(), std::move(v)});
  }
  return out;
}

}  // namespace

// The owner's resources as this robot sees them: a request per check and reservation.
class DemandExchange::RemoteLedger final : public DemandTarget {
 public:
  RemoteLedger(DemandExchange& exchange, std::string owner) : ex_(exchange), owner_(std::move(owner)) {}

  const std::string& owner() const override { return owner_; }

  std::shared_ptr<const ResourceKind> kind_of(std::string_view name) const override {
    for (const RobotPresence& r : ex_.plane_.robots()) {
      if (r.robot_id != owner_) continue;
      for (const auto& res : r.resources) {
        if (res.name == name) return ex_.kinds_.find(res.kind);
      }
    }
    return nullptr;
  }

  Admission check(const std::vector<Demand>& extra, Time t) const override {
    Admission out;
    auto reply = ask(DemandKind::kCheck, extra, t);
    if (!reply) {
      out.refusals.push_back(reply.error().message());
      return out;
    }
    out.refusals = reply->refusals;
    out.explanations = reply->explanations;
    if (!reply->admitted && out.refusals.empty()) out.refusals.push_back(owner_ + " refused without a reason");
    return out;
  }

  Status reserve(std::vector<Demand> demands, Time t) override {
    auto reply = ask(DemandKind::kReserve, demands, t);
    if (!reply) {
      // The owner may have reserved and its reply be late: take it back.
      std::set<std::string> holders;
      for (const Demand& d : demands) holders.insert(d.holder);
      for (const std::string& h : holders) ex_.send(release_message(h));
      return Error(ErrorCode::kResourceExceeded, reply.error().message());
    }
    if (!reply->admitted) {
      std::string why;
      for (const std::string& r : reply->refusals) why += (why.empty() ? "" : "; ") + r;
      return Error(ErrorCode::kResourceExceeded, why.empty() ? owner_ + " refused" : why);
    }
    for (Demand& d : demands) held_[d.holder].push_back(std::move(d));
    return {};
  }

  std::size_t release(std::string_view holder) override {
    auto it = held_.find(holder);
    if (it == held_.end()) return 0;
    const std::size_t n = it->second.size();
    ex_.send(release_message(it->first));
    held_.erase(it);
    return n;
  }

  std::map<std::string, std::vector<Demand>, std::less<>>& held() { return held_; }

 private:
  Result<DemandMessage> ask(DemandKind kind, const std::vector<Demand>& demands, Time t) const {
    COMUTAR_ASSIGN_OR_RETURN(auto values, values_of(demands, owner_, t));
    DemandMessage m;
    m.kind = kind;
    m.owner = owner_;
    m.demands = std::move(values);
    return ex_.ask(std::move(m));
  }
  DemandMessage release_message(const std::string& holder) const {
    DemandMessage m;
    m.kind = DemandKind::kRelease;
    m.sender = ex_.id_;
    m.owner = owner_;
    m.holder = holder;
    return m;
  }

  DemandExchange& ex_;
  std::string owner_;
  std::map<std::string, std::vector<Demand>, std::less<>> held_;  // what the owner holds for us
};

DemandExchange::DemandExchange(DataPlane& plane, Robot& robot, Mutex& robot_mutex,
                               const ResourceKindRegistry& kinds, Clock clock, DemandExchangeOptions options)
    : plane_(plane),
      robot_(robot),
      robot_mutex_(robot_mutex),
      kinds_(kinds),
      clock_(std::move(clock)),
      options_(options),
      id_(robot.id()) {
  worker_ = std::thread([this] { serve(); });
  plane_.on_demand([this](const DemandMessage& m) { receive(m); });
}

DemandExchange::~DemandExchange() { stop(); }

void DemandExchange::stop() {
  {
    MutexLock lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  cv_.notify_all();
  plane_.on_demand(nullptr);
  if (worker_.joinable()) worker_.join();
  MutexLock lock(robot_mutex_);
  std::vector<std::string> holders;
  for (const auto& [holder, lease] : guests_) holders.push_back(holder);
  for (const std::string& h : holders) revoke_guest(h, id_ + " is stopping");
}

DemandTarget* DemandExchange::remote(std::string_view owner) {
  robot_mutex_.assert_held();  // called from inside Robot, whose callers hold its lock
  auto it = remotes_.find(owner);
  if (it != remotes_.end()) return it->second.get();
  if (live_robots().count(std::string(owner)) == 0) return nullptr;
  auto made = std::make_unique<RemoteLedger>(*this, std::string(owner));
  DemandTarget* out = made.get();
  remotes_.emplace(std::string(owner), std::move(made));
  return out;
}

std::set<std::string> DemandExchange::live_robots() const {
  std::set<std::string> out;
  for (const RobotPresence& r : plane_.robots()) out.insert(r.robot_id);
  return out;
}

void DemandExchange::send(const DemandMessage& m) {
  Status s = plane_.send_demand(m);
  if (!s.ok()) event(std::string("cannot send ") + to_string(m.kind) + " to " + m.owner + ": " + s.message());
}

void DemandExchange::event(const std::string& line) {
  std::function<void(const std::string&)> cb;
  {
    MutexLock lock(mutex_);
    cb = on_event_;
  }
  if (cb) cb(line);
}

void DemandExchange::on_event(std::function<void(const std::string&)> callback) {
  MutexLock lock(mutex_);
  on_event_ = std::move(callback);
}

Result<DemandMessage> DemandExchange::ask(DemandMessage request) {
  MutexLock lock(mutex_);
  if (stopping_) return Error(ErrorCode::kFailedPrecondition, id_ + " is stopping");
  request.sender = id_;
  request.request_id = id_ + "/" + std::to_string(++next_request_);
  const std::string rid = request.request_id;
  pending_[rid] = std::nullopt;
  ++stats_.requests;
  // Sent twice if need be: a robot seen on the presence topic may not be matched on this one
  // yet, and a first message would be lost. Both are idempotent (a repeated reservation
  // replaces the first).
  const auto half = std::chrono::duration<double>(options_.reply_timeout / 2);
  for (int attempt = 0; attempt < 2; ++attempt) {
    lock.unlock();
    send(request);  // a participant in this process may answer before send returns
    lock.lock();
    if (lock.wait_for(cv_, half, [&] {
          mutex_.assert_held();
          return pending_[rid].has_value() || stopping_;
        })) {
      break;
    }
  }
  std::optional<DemandMessage> reply = std::move(pending_[rid]);
  pending_.erase(rid);
  if (!reply) {
    ++stats_.timeouts;
    const std::string whose = request.demands.empty() ? std::string("the") : request.demands.front().holder + "'s";
    return Error(ErrorCode::kResourceExceeded, request.owner + " did not answer the " + to_string(request.kind) + " of " + whose +
                                                   " demands within " + format_fixed(options_.reply_timeout, 2) + " s");
  }
  return *reply;
}

void DemandExchange::receive(const DemandMessage& m) {
  if (m.sender == id_) return;
  MutexLock lock(mutex_);
  if (m.kind == DemandKind::kReply) {
    auto it = pending_.find(m.request_id);
    if (it != pending_.end() && !it->second) {
      it->second = m;
      cv_.notify_all();
    }
  } else if (m.kind == DemandKind::kRevoke) {
    if (robot_of(m.holder) == id_) revocations_.push_back(m);
  } else if (m.owner == id_ && !stopping_) {
    inbox_.push_back(m);
    cv_.notify_all();
  }
}

void DemandExchange::serve() {
  MutexLock lock(mutex_);
  for (;;) {
    lock.wait(cv_, [&] {
      mutex_.assert_held();
      return stopping_ || !inbox_.empty();
    });
    if (stopping_) return;
    DemandMessage m = std::move(inbox_.front());
    inbox_.pop_front();
    lock.unlock();
    {
      MutexLock robot_lock(robot_mutex_);
      handle(m);
    }
    lock.lock();
  }
}

// The demands of one request, as this ledger holds them: φ returns the value last sent, until
// renewed. Demands that are not the sender's own, or of the wrong kind, are refused.
struct DemandExchange::Incoming {
  std::map<std::string, std::shared_ptr<std::vector<DemandMessage::Value>>> values;  // by holder
  std::vector<Demand> demands;
  std::vector<std::string> refusals;
};

void DemandExchange::handle_release(const DemandMessage& m) {
  if (robot_of(m.holder) != m.sender) return;  // only a holder's own robot lets go of it
  if (guests_.erase(m.holder) > 0) {
    robot_.ledger().release(m.holder);
    event(m.holder + " released its demands on " + id_);
  }
}

// A renewal: φ's current values. Changed values are admitted again (Eq. 5 with the new values in
// place of the old), or the lease is revoked with the reason.
void DemandExchange::handle_update(const DemandMessage& m, const Incoming& in, Time t) {
  ResourceLedger& ledger = robot_.ledger();
  auto it = guests_.find(m.holder);
  if (it == guests_.end()) {  // dropped here already (or never held): the holder must know
    send_revoke(m.holder, id_ + " holds no demands of " + m.holder);
    return;
  }
  it->second.renewed = t;
  auto fresh = in.values.find(m.holder);
  if (!in.refusals.empty() || fresh == in.values.end()) return;
  if (same_values(*it->second.values, *fresh->second)) return;
  ledger.release(m.holder);
  if (ledger.reserve(in.demands, t).ok()) {
    it->second.values = fresh->second;
    return;
  }
  const Admission why = ledger.check(in.demands, t);
  revoke_guest(m.holder, why.refusals.empty() ? "its new demands no longer fit" : why.refusals.front());
}

void DemandExchange::answer(const DemandMessage& m, Incoming& in, Time t) {
  ResourceLedger& ledger = robot_.ledger();
  DemandMessage reply;
  reply.kind = DemandKind::kReply;
  reply.request_id = m.request_id;
  reply.sender = id_;
  reply.owner = id_;
  reply.refusals = std::move(in.refusals);
  if (reply.refusals.empty()) {
    // A reservation repeated (its reply was lost) replaces the one before.
    if (m.kind == DemandKind::kReserve) {
      for (const auto& [holder, v] : in.values) {
        if (guests_.erase(holder) > 0) ledger.release(holder);
      }
    }
    Admission a = ledger.check(in.demands, t);
    reply.refusals = a.refusals;
    reply.explanations = a.explanations;
    if (a.admitted() && m.kind == DemandKind::kReserve) {
      Status s = ledger.reserve(in.demands, t);
      if (!s.ok()) reply.refusals.push_back(s.message());
    }
  }
  reply.admitted = reply.refusals.empty();
  {
    MutexLock lock(mutex_);
    if (!reply.admitted) {
      ++stats_.refused;
    } else if (m.kind == DemandKind::kReserve) {
      ++stats_.admitted;
    }
  }
  if (!reply.admitted) {
    event(id_ + " refused " + m.sender + "'s " + to_string(m.kind) + ": " + reply.refusals.front());
  } else if (m.kind == DemandKind::kReserve) {
    for (const auto& [holder, v] : in.values) {
      guests_[holder] = Lease{t, v};
      event(id_ + " admitted " + holder + "'s demands on its resources (" + std::to_string(v->size()) + ")");
    }
  }
  send(reply);
}

void DemandExchange::handle(const DemandMessage& m) {
  const Time t = clock_();
  if (m.kind == DemandKind::kRelease) return handle_release(m);
  if (m.kind != DemandKind::kCheck && m.kind != DemandKind::kReserve && m.kind != DemandKind::kUpdate) return;
  Incoming in;
  for (const DemandMessage::Value& v : m.demands) {
    if (robot_of(v.holder) != m.sender) {
      in.refusals.push_back(m.sender + " sent a demand of " + v.holder + ", which is not its own");
      continue;
    }
    auto kind = robot_.ledger().kind_of(v.resource);
    if (kind && kind->name() != v.kind) {
      in.refusals.push_back(v.holder + " constrains " + v.resource + "@" + id_ + " as " + v.kind +
                            " but it is of kind " + std::string(kind->name()));
      continue;
    }
    auto& held = in.values[v.holder];
    if (!held) held = std::make_shared<std::vector<DemandMessage::Value>>();
    const std::size_t i = held->size();
    held->push_back(v);
    in.demands.push_back(Demand{v.holder, v.resource,
                                ConstraintFunction(ResourceRef::on_robot(id_, v.resource), v.kind,
                                                   [held, i](Time) { return (*held)[i].value; }),
                                nullptr});
  }
  if (m.kind == DemandKind::kUpdate) return handle_update(m, in, t);
  answer(m, in, t);
}

void DemandExchange::revoke_guest(const std::string& holder, const std::string& reason) {
  robot_.ledger().release(holder);
  guests_.erase(holder);
  {
    MutexLock lock(mutex_);
    ++stats_.revoked;
  }
  send_revoke(holder, reason);
  event(id_ + " dropped " + holder + "'s demands: " + reason);
}

void DemandExchange::send_revoke(const std::string& holder, const std::string& reason) {
  DemandMessage m;
  m.kind = DemandKind::kRevoke;
  m.sender = id_;
  m.owner = id_;
  m.holder = holder;
  m.reason = reason;
  send(m);
}

void DemandExchange::tick(Time t) {
  robot_mutex_.assert_held();  // RobotNode::step holds it (the same lock, by another name)
  std::vector<std::pair<std::string, std::string>> lost;  // our holder, why
  std::vector<DemandMessage> revoked;
  {
    MutexLock lock(mutex_);
    revoked.swap(revocations_);
  }
  for (const DemandMessage& r : revoked) {
    for (auto& [owner, remote] : remotes_) {
      if (owner == r.sender && remote->held().count(r.holder) != 0) {
        remote->held().erase(r.holder);  // the owner holds nothing of it any more
        lost.emplace_back(r.holder, r.sender + " dropped its demands: " + r.reason);
      }
    }
  }
  if (t + 1e-9 >= next_refresh_) {
    next_refresh_ = t + options_.refresh;
    const std::set<std::string> live = live_robots();
    for (auto& [owner, remote] : remotes_) {
      for (const auto& [holder, demands] : remote->held()) {
        if (live.count(owner) == 0) {
          lost.emplace_back(holder, owner + ", which holds its demands, left the domain");
          continue;
        }
        auto values = values_of(demands, owner, t);
        if (!values) {
          lost.emplace_back(holder, values.error().message());
          continue;
        }
        DemandMessage m;
        m.kind = DemandKind::kUpdate;
        m.sender = id_;
        m.owner = owner;
        m.holder = holder;
        m.demands = std::move(*values);
        send(m);
      }
    }
    std::vector<std::pair<std::string, std::string>> expired;
    for (const auto& [holder, lease] : guests_) {
      if (live.count(robot_of(holder)) == 0) {
        expired.emplace_back(holder, robot_of(holder) + " left the domain");
      } else if (t - lease.renewed > options_.lease) {
        expired.emplace_back(holder, "not renewed for " + format_fixed(t - lease.renewed, 1) + " s");
      }
    }
    for (const auto& [holder, why] : expired) revoke_guest(holder, why);
  }
  for (const auto& [holder, why] : lost) {
    {
      MutexLock lock(mutex_);
      ++stats_.lost;
    }
    const std::string instance = holder.substr(id_.size() + 1);
    auto st = robot_.state(instance);
    if (st && (*st == ActionState::kAdmitted || *st == ActionState::kActive)) (void)robot_.fail(instance, why, t);
    event(holder + " lost its demands: " + why);
  }
}

std::vector<std::string> DemandExchange::guests() const {
  MutexLock lock(robot_mutex_);
  std::vector<std::string> out;
  for (const auto& [holder, lease] : guests_) out.push_back(holder);
  return out;
}

DemandExchange::Stats DemandExchange::stats() const {
  MutexLock lock(mutex_);
  return stats_;
}

}  // namespace comutar
