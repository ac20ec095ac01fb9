#include "dispatch/task_store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

#include "distributed/dds_market.hpp"
#include "model/format.hpp"
#include "model/sync.hpp"

namespace comutar {

namespace {

using json = nlohmann::json;

constexpr const char* kSchema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE tasks(
  id TEXT PRIMARY KEY,
  kind TEXT NOT NULL,
  params TEXT NOT NULL,
  at REAL NOT NULL,
  state TEXT NOT NULL,
  holder TEXT,
  progress REAL NOT NULL DEFAULT 0,
  allocations INTEGER NOT NULL DEFAULT 0,
  gave_up TEXT NOT NULL DEFAULT '[]',
  reason TEXT NOT NULL DEFAULT '',
  completed_at REAL,
  submitted REAL NOT NULL,
  updated REAL NOT NULL);
CREATE TABLE transitions(
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  task_id TEXT NOT NULL REFERENCES tasks(id),
  t REAL NOT NULL,
  wall TEXT NOT NULL,
  what TEXT NOT NULL,
  state TEXT NOT NULL,
  detail TEXT NOT NULL);
CREATE INDEX transitions_by_task ON transitions(task_id, seq);
)sql";

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

// The connection and its prepared statements; every use is under `mutex`.
struct TaskStore::Db {
  Mutex mutex;
  sqlite3* handle = nullptr;
  ~Db() {
    if (handle != nullptr) sqlite3_close_v2(handle);
  }
  std::string error() const { return handle != nullptr ? sqlite3_errmsg(handle) : "out of memory"; }
  // Runs statements that return nothing.
  Status exec(const std::string& sql) {
    char* message = nullptr;
    if (sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, &message) == SQLITE_OK) return {};
    std::string why = message != nullptr ? message : error();
    sqlite3_free(message);
    return Error(ErrorCode::kInternal, why);
  }
};

namespace {

// One prepared statement, finalized when it goes.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) { ok_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) == SQLITE_OK; }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return ok_; }
  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& number(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Statement& integer(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  // SQLITE_ROW, SQLITE_DONE, or an error code.
  int step() { return sqlite3_step(stmt_); }
  std::string column_text(int i) const {
    const unsigned char* p = sqlite3_column_text(stmt_, i);
    return p != nullptr ? reinterpret_cast<const char*>(p) : "";
  }
  double column_number(int i) const { return sqlite3_column_double(stmt_, i); }
  std::int64_t column_integer(int i) const { return sqlite3_column_int64(stmt_, i); }
  bool column_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::string error() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  bool ok_ = false;
};

// The single integer a PRAGMA returns.
Result<std::int64_t> pragma_integer(sqlite3* db, const char* sql) {
  Statement s(db, sql);
  if (!s.ok()) return Error(ErrorCode::kFailedPrecondition, s.error());
  if (s.step() != SQLITE_ROW) return Error(ErrorCode::kFailedPrecondition, s.error());
  return s.column_integer(0);
}

}  // namespace

std::string holder_to_json(const Bid& bid) {
  return json{{"task_id", bid.task_id}, {"bidder", bid.bidder},   {"instance", bid.instance}, {"coalition", bid.coalition},
              {"cost", bid.cost},       {"round", bid.round},     {"held", bid.held}}
      .dump();
}

Result<Bid> holder_from_json(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Error(ErrorCode::kInvalidArgument, "a holder is not a JSON object");
  try {
    Bid b;
    b.task_id = j.at("task_id").get<std::string>();
    b.bidder = j.at("bidder").get<std::string>();
    b.instance = j.at("instance").get<std::string>();
    b.coalition = j.at("coalition").get<std::vector<std::string>>();
    b.cost = j.at("cost").get<double>();
    b.round = j.value("round", std::string());
    b.held = j.value("held", true);
    return b;
  } catch (const json::exception& e) {
    return Error(ErrorCode::kInvalidArgument, std::string("a holder misses a field: ") + e.what());
  }
}

TaskStore::TaskStore(std::filesystem::path file, std::unique_ptr<Db> db) : file_(std::move(file)), db_(std::move(db)) {}

TaskStore::~TaskStore() = default;

Result<std::unique_ptr<TaskStore>> TaskStore::open(const std::filesystem::path& file) {
  auto db = std::make_unique<Db>();
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX;
  if (sqlite3_open_v2(file.c_str(), &db->handle, flags, nullptr) != SQLITE_OK) {
    return Error(ErrorCode::kFailedPrecondition, "cannot open the task store " + file.string() + ": " + db->error());
  }
  sqlite3_extended_result_codes(db->handle, 1);
  sqlite3_busy_timeout(db->handle, 200);
  std::unique_ptr<TaskStore> store(new TaskStore(file, std::move(db)));
  if (Status s = store->prepare(); !s.ok()) {
    return Error(s.error().code(), file.string() + ": " + s.message());
  }
  return store;
}

// Recognises the file (or makes it a store), takes its lock, checks it.
Status TaskStore::prepare() {
  sqlite3* h = db_->handle;
  auto app = pragma_integer(h, "PRAGMA application_id");
  if (!app) {
    const int code = sqlite3_errcode(h) & 0xff;
    if (code == SQLITE_BUSY || code == SQLITE_LOCKED) {
      return Error(ErrorCode::kFailedPrecondition, "in use by another dispatcher (" + app.error().message() + ")");
    }
    if (code == SQLITE_CORRUPT) return Error(ErrorCode::kFailedPrecondition, "corrupt: " + app.error().message());
    return Error(ErrorCode::kFailedPrecondition, "not a comutar task store: " + app.error().message());
  }
  COMUTAR_ASSIGN_OR_RETURN(const std::int64_t tables, pragma_integer(h, "SELECT count(*) FROM sqlite_master"));
  if (*app == 0 && tables > 0) {
    return Error(ErrorCode::kFailedPrecondition,
                 "not a comutar task store: a SQLite database of another application (" + std::to_string(tables) +
                     " schema object(s), no comutar application id); it was left as it is");
  }
  if (*app != 0 && *app != kApplicationId) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08llx", static_cast<unsigned long long>(*app));
    return Error(ErrorCode::kFailedPrecondition,
                 std::string("not a comutar task store: a SQLite database of another application (application_id ") +
                     hex + "); it was left as it is");
  }
  // One dispatcher per store: the exclusive lock is taken by the first write and kept.
  COMUTAR_RETURN_IF_ERROR(db_->exec("PRAGMA locking_mode=EXCLUSIVE"));
  Status wal = db_->exec("PRAGMA journal_mode=WAL");
  if (!wal.ok()) {
    return Error(ErrorCode::kFailedPrecondition, "in use by another process, or not writable (" + wal.message() + ")");
  }
  COMUTAR_RETURN_IF_ERROR(db_->exec("PRAGMA synchronous=FULL"));
  if (Status locked = db_->exec("BEGIN IMMEDIATE; COMMIT"); !locked.ok()) {
    return Error(ErrorCode::kFailedPrecondition, "in use by another dispatcher (" + locked.message() + ")");
  }
  if (*app == 0) {  // new: the schema, the mission clock's zero
    const std::string sql = std::string("BEGIN IMMEDIATE;") + kSchema + "PRAGMA application_id=" +
                            std::to_string(kApplicationId) + "; PRAGMA user_version=" + std::to_string(kSchemaVersion) +
                            "; INSERT INTO meta VALUES('epoch', '" + format_fixed(unix_now(), 6) +
                            "'); INSERT INTO meta VALUES('created_by', 'comutar'); COMMIT;";
    if (Status s = db_->exec(sql); !s.ok()) {
      (void)db_->exec("ROLLBACK");
      return Error(ErrorCode::kInternal, "cannot create the store's schema: " + s.message());
    }
  }
  COMUTAR_ASSIGN_OR_RETURN(const std::int64_t version, pragma_integer(h, "PRAGMA user_version"));
  if (version > kSchemaVersion) {
    return Error(ErrorCode::kFailedPrecondition, "written by a newer comutar: store schema version " +
                                                     std::to_string(version) + ", this one reads up to " +
                                                     std::to_string(kSchemaVersion));
  }
  {
    Statement check(h, "PRAGMA quick_check");
    if (!check.ok() || check.step() != SQLITE_ROW) return Error(ErrorCode::kFailedPrecondition, "corrupt: " + check.error());
    if (const std::string verdict = check.column_text(0); verdict != "ok") {
      return Error(ErrorCode::kFailedPrecondition, "corrupt: " + verdict);
    }
  }
  Statement epoch(h, "SELECT value FROM meta WHERE key = 'epoch'");
  if (!epoch.ok() || epoch.step() != SQLITE_ROW) {
    return Error(ErrorCode::kFailedPrecondition, "corrupt: the store has no epoch (" + epoch.error() + ")");
  }
  epoch_ = std::strtod(epoch.column_text(0).c_str(), nullptr);
  COMUTAR_RETURN_IF_ERROR(db_->exec(
      "INSERT INTO meta VALUES('boots', '1') ON CONFLICT(key) DO UPDATE SET value = CAST(value AS INTEGER) + 1"));
  Statement boots(h, "SELECT CAST(value AS INTEGER) FROM meta WHERE key = 'boots'");
  if (!boots.ok() || boots.step() != SQLITE_ROW) return Error(ErrorCode::kInternal, "cannot count the store's boots");
  boot_ = boots.column_integer(0);
  return {};
}

Status TaskStore::write_locked(const TaskRecord& r, const TaskEvent& e) {
  sqlite3* h = db_->handle;
  const char* upsert =
      "INSERT INTO tasks(id, kind, params, at, state, holder, progress, allocations, gave_up, reason, completed_at, "
      "submitted, updated) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?13, ?12) "
      "ON CONFLICT(id) DO UPDATE SET kind = ?2, params = ?3, at = ?4, state = ?5, holder = ?6, progress = ?7, "
      "allocations = ?8, gave_up = ?9, reason = ?10, completed_at = ?11, updated = ?12";
  Statement row(h, upsert);
  if (!row.ok()) return Error(ErrorCode::kInternal, row.error());
  row.text(1, r.spec.id).text(2, r.spec.kind).text(3, params_to_json(r.spec.params)).number(4, r.inserted);
  row.text(5, state_name(r.state));
  if (r.holder) {
    row.text(6, holder_to_json(*r.holder));
  } else {
    row.null(6);
  }
  row.number(7, r.progress).integer(8, static_cast<std::int64_t>(r.allocations));
  row.text(9, json(std::vector<std::string>(r.gave_up.begin(), r.gave_up.end())).dump()).text(10, r.reason);
  if (r.completed_at) {
    row.number(11, *r.completed_at);
  } else {
    row.null(11);
  }
  row.number(12, e.t).number(13, r.submitted);
  if (row.step() != SQLITE_DONE) return Error(ErrorCode::kInternal, "cannot store task " + r.spec.id + ": " + row.error());
  Statement step(h, "INSERT INTO transitions(task_id, t, wall, what, state, detail) VALUES(?1, ?2, ?3, ?4, ?5, ?6)");
  if (!step.ok()) return Error(ErrorCode::kInternal, step.error());
  step.text(1, r.spec.id).number(2, e.t).text(3, utc_now()).text(4, e.what).text(5, state_name(r.state)).text(6, e.detail);
  if (step.step() != SQLITE_DONE) {
    return Error(ErrorCode::kInternal, "cannot store a step of task " + r.spec.id + ": " + step.error());
  }
  return {};
}

Status TaskStore::write(const TaskRecord& record, const TaskEvent& event) { return write_all({{record, event}}); }

Status TaskStore::write_all(const std::vector<std::pair<TaskRecord, TaskEvent>>& steps) {
  MutexLock lock(db_->mutex);
  COMUTAR_RETURN_IF_ERROR(db_->exec("BEGIN IMMEDIATE"));
  for (const auto& [record, event] : steps) {
    if (Status s = write_locked(record, event); !s.ok()) {
      (void)db_->exec("ROLLBACK");
      return s;
    }
  }
  if (Status s = db_->exec("COMMIT"); !s.ok()) {
    (void)db_->exec("ROLLBACK");
    return Error(ErrorCode::kInternal, "cannot commit to the task store " + file_.string() + ": " + s.message());
  }
  return {};
}

bool TaskStore::contains(const std::string& task_id) const {
  MutexLock lock(db_->mutex);
  Statement s(db_->handle, "SELECT 1 FROM tasks WHERE id = ?1");
  return s.ok() && s.text(1, task_id).step() == SQLITE_ROW;
}

Status TaskStore::adopt_epoch(double epoch) {
  if (count() != 0) return Error(ErrorCode::kFailedPrecondition, "the store holds tasks: its mission clock stays");
  MutexLock lock(db_->mutex);
  COMUTAR_RETURN_IF_ERROR(db_->exec("UPDATE meta SET value = '" + format_fixed(epoch, 6) + "' WHERE key = 'epoch'"));
  epoch_ = epoch;
  return {};
}

std::size_t TaskStore::count() const {
  MutexLock lock(db_->mutex);
  Statement s(db_->handle, "SELECT count(*) FROM tasks");
  return s.ok() && s.step() == SQLITE_ROW ? static_cast<std::size_t>(s.column_integer(0)) : 0;
}

Result<std::vector<TaskRecord>> TaskStore::tasks() const {
  MutexLock lock(db_->mutex);
  Statement s(db_->handle,
              "SELECT id, kind, params, at, state, holder, progress, allocations, gave_up, reason, completed_at, "
              "submitted FROM tasks ORDER BY submitted, rowid");
  if (!s.ok()) return Error(ErrorCode::kInternal, s.error());
  std::vector<TaskRecord> out;
  int rc = SQLITE_ROW;
  while ((rc = s.step()) == SQLITE_ROW) {
    TaskRecord r;
    const std::string id = s.column_text(0);
    auto bad = [&](const std::string& why) { return Error(ErrorCode::kFailedPrecondition, "task " + id + ": " + why); };
    COMUTAR_ASSIGN_OR_RETURN(Parameters params, params_from_json(s.column_text(2)));
    r.spec = TaskSpec{id, s.column_text(1), std::move(params)};
    r.inserted = s.column_number(3);
    const auto state = state_from_name(s.column_text(4));
    if (!state) return bad("unknown state '" + s.column_text(4) + "'");
    r.state = *state;
    if (!s.column_null(5)) {
      auto holder = holder_from_json(s.column_text(5));
      if (!holder) return bad(holder.error().message());
      r.holder = *holder;
    }
    r.progress = s.column_number(6);
    r.checkpoint = r.progress;
    r.allocations = static_cast<std::size_t>(s.column_integer(7));
    const json gave_up = json::parse(s.column_text(8), nullptr, false);
    if (!gave_up.is_array()) return bad("gave_up is not a list");
    for (const auto& g : gave_up) {
      if (g.is_string()) r.gave_up.insert(g.get<std::string>());
    }
    r.reason = s.column_text(9);
    if (!s.column_null(10)) r.completed_at = s.column_number(10);
    r.submitted = s.column_number(11);
    out.push_back(std::move(r));
  }
  if (rc != SQLITE_DONE) return Error(ErrorCode::kFailedPrecondition, "cannot read the tasks: " + s.error());
  return out;
}

Result<std::vector<StoredTransition>> TaskStore::transitions(const std::string& task_id) const {
  MutexLock lock(db_->mutex);
  Statement s(db_->handle,
              "SELECT seq, task_id, t, wall, what, state, detail FROM transitions "
              "WHERE ?1 = '' OR task_id = ?1 ORDER BY seq");
  if (!s.ok()) return Error(ErrorCode::kInternal, s.error());
  s.text(1, task_id);
  std::vector<StoredTransition> out;
  int rc = SQLITE_ROW;
  while ((rc = s.step()) == SQLITE_ROW) {
    StoredTransition st;
    st.seq = s.column_integer(0);
    st.event = TaskEvent{s.column_text(1), s.column_number(2), s.column_text(4), s.column_text(6)};
    st.wall = s.column_text(3);
    st.state = s.column_text(5);
    out.push_back(std::move(st));
  }
  if (rc != SQLITE_DONE) return Error(ErrorCode::kFailedPrecondition, "cannot read the transitions: " + s.error());
  return out;
}

}  // namespace comutar
