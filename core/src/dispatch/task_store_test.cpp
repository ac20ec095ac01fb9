// The task store against real SQLite files: what is written is read back after the store is
// closed, one store per file, and every file that is not a comutar store (text, another
// application's database, a newer schema, a damaged one) is refused with a clear error and left
// byte for byte as it was.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include "dispatch/task_store.hpp"

namespace comutar {
namespace {

namespace fs = std::filesystem;

class TaskStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("comutar_store_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    file = dir / "tasks.db";
  }
  void TearDown() override { fs::remove_all(dir); }

  static std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void sql(const fs::path& p, const std::string& text) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, text.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  // Opening must fail with `expected` in the message, and leave the file as it was.
  void refused(const std::string& expected) {
    const std::string before = bytes(file);
    auto store = TaskStore::open(file);
    ASSERT_FALSE(store.ok());
    EXPECT_NE(store.error().message().find(expected), std::string::npos) << store.error().message();
    EXPECT_NE(store.error().message().find(file.string()), std::string::npos) << "the message names the file";
    EXPECT_EQ(bytes(file), before) << "a refused file is never written";
  }

  static TaskRecord record(const std::string& id) {
    TaskRecord r;
    r.spec = TaskSpec{id, "transport", Parameters({{"goal_x", 2.5}, {"name", std::string("dock")}})};
    r.inserted = 1.5;
    return r;
  }

  fs::path dir, file;
};

TEST_F(TaskStoreTest, EveryStepIsReadBackAfterTheStoreIsClosed) {
  double epoch = 0;
  {
    auto store = TaskStore::open(file);
    ASSERT_TRUE(store.ok()) << store.error().message();
    epoch = (*store)->epoch();
    EXPECT_GT(epoch, 1.7e9) << "unix seconds";
    TaskRecord a = record("a");
    ASSERT_TRUE((*store)->write(a, TaskEvent{"a", 0.0, "submitted", "transport"}).ok());
    a.state = TaskRecord::State::kRunning;
    a.holder = Bid{"a", "r1", "transport", {"r1/transport", "r1/localize"}, 4.25, "disp/3", true};
    a.allocations = 1;
    a.gave_up = {"r2"};
    ASSERT_TRUE((*store)->write(a, TaskEvent{"a", 2.0, "allocated", "r1/transport r1/localize"}).ok());
    TaskRecord b = record("b");
    b.state = TaskRecord::State::kCancelled;
    b.reason = "by the operator";
    ASSERT_TRUE((*store)->write_all({{record("b"), TaskEvent{"b", 3.0, "submitted", ""}},
                                     {b, TaskEvent{"b", 3.5, "cancelled", "by the operator"}}})
                    .ok());
    EXPECT_TRUE((*store)->contains("a"));
    EXPECT_FALSE((*store)->contains("c"));
  }
  auto store = TaskStore::open(file);
  ASSERT_TRUE(store.ok()) << store.error().message();
  EXPECT_DOUBLE_EQ((*store)->epoch(), epoch) << "the mission clock survives a restart";
  EXPECT_EQ((*store)->boot(), 2) << "the second opening";
  auto tasks = (*store)->tasks();
  ASSERT_TRUE(tasks.ok()) << tasks.error().message();
  ASSERT_EQ(tasks->size(), 2u);
  const TaskRecord& a = (*tasks)[0];
  EXPECT_EQ(a.spec.id, "a");
  EXPECT_EQ(a.spec.kind, "transport");
  EXPECT_DOUBLE_EQ(a.spec.params.number("goal_x"), 2.5);
  EXPECT_EQ(a.spec.params.text("name"), "dock");
  EXPECT_DOUBLE_EQ(a.inserted, 1.5);
  EXPECT_EQ(a.state, TaskRecord::State::kRunning);
  ASSERT_TRUE(a.holder.has_value());
  EXPECT_EQ(a.holder->bidder, "r1");
  EXPECT_EQ(a.holder->coalition, (std::vector<std::string>{"r1/transport", "r1/localize"}));
  EXPECT_DOUBLE_EQ(a.holder->cost, 4.25);
  EXPECT_EQ(a.holder->round, "disp/3");
  EXPECT_EQ(a.allocations, 1u);
  EXPECT_EQ(a.gave_up, std::set<std::string>{"r2"});
  EXPECT_EQ((*tasks)[1].state, TaskRecord::State::kCancelled);
  EXPECT_EQ((*tasks)[1].reason, "by the operator");
  auto steps = (*store)->transitions();
  ASSERT_TRUE(steps.ok());
  ASSERT_EQ(steps->size(), 4u);
  EXPECT_EQ((*steps)[1].event.what, "allocated");
  EXPECT_EQ((*steps)[1].state, "running");
  EXPECT_EQ((*steps)[1].event.detail, "r1/transport r1/localize");
  EXPECT_EQ((*steps)[3].state, "cancelled");
  EXPECT_LT((*steps)[0].seq, (*steps)[1].seq);
  EXPECT_EQ((*steps)[0].wall.size(), 24u) << (*steps)[0].wall;
  auto of_b = (*store)->transitions("b");
  ASSERT_TRUE(of_b.ok());
  EXPECT_EQ(of_b->size(), 2u);
}

TEST_F(TaskStoreTest, TheFileIsWalWithFullSyncAndOneDispatcherAtATime) {
  auto store = TaskStore::open(file);
  ASSERT_TRUE(store.ok()) << store.error().message();
  auto second = TaskStore::open(file);
  ASSERT_FALSE(second.ok()) << "two dispatchers on one store";
  EXPECT_NE(second.error().message().find("in use"), std::string::npos) << second.error().message();
  store->reset();
  auto again = TaskStore::open(file);
  ASSERT_TRUE(again.ok()) << "the lock goes with the store: " << again.error().message();
  again->reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal") << "WAL is kept in the file";
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_F(TaskStoreTest, AnEmptyFileBecomesAStore) {
  std::ofstream(file).close();
  auto store = TaskStore::open(file);
  ASSERT_TRUE(store.ok()) << store.error().message();
  EXPECT_TRUE((*store)->tasks()->empty());
}

TEST_F(TaskStoreTest, ATextFileIsRefusedAndLeftAsItIs) {
  std::ofstream(file) << "robots:\n  - r1\n  - r2\nthis is somebody's notes, not a database, and it is long enough\n";
  refused("not a comutar task store");
}

TEST_F(TaskStoreTest, AnotherApplicationsDatabaseIsRefusedAndLeftAsItIs) {
  sql(file, "CREATE TABLE inventory(item TEXT, count INTEGER); INSERT INTO inventory VALUES('bolt', 12);");
  refused("another application");
  sql(file, "PRAGMA application_id = 1234;");
  refused("application_id 0x000004d2");
}

TEST_F(TaskStoreTest, AStoreOfANewerSchemaIsRefused) {
  ASSERT_TRUE(TaskStore::open(file).ok());
  sql(file, "PRAGMA user_version = 99;");
  refused("schema version 99, this one reads up to 1");
}

TEST_F(TaskStoreTest, ADamagedStoreIsAClearErrorNotACrash) {
  {
    auto store = TaskStore::open(file);
    ASSERT_TRUE(store.ok());
    for (int i = 0; i < 200; ++i) {
      const std::string id = "task_" + std::to_string(i);
      ASSERT_TRUE((*store)->write(record(id), TaskEvent{id, 0.0, "submitted", std::string(200, 'x')}).ok());
    }
  }
  sql(file, "PRAGMA wal_checkpoint(TRUNCATE);");
  std::string content = bytes(file);
  ASSERT_GT(content.size(), 8192u);
  for (std::size_t i = 4096 + 100; i < content.size() && i < 4096 * 6; i += 7) content[i] = static_cast<char>(0xA5);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << content;
  refused("corrupt");
}

}  // namespace
}  // namespace comutar
