// The task supervisor's life cycle (paper §III-E), asserted on its records: insertion at the
// task's time, retries while nobody bids, completion releasing the coalition, a broken coalition
// re-formed over what remains, give-up after no progress (and the robot that gave up left out),
// a member leaving, one task per robot without multitasking. The robots, plugins, market and
// auctioneer are real (in process); only what the supervisor watches (TaskObserver) is scripted,
// so each test decides what the robots report.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "allocation/task_supervisor.hpp"
#include "in_process_fleet.hpp"

namespace comutar {
namespace {

// What the supervisor sees of the robots, set by the test.
class ScriptedObserver final : public TaskObserver {
 public:
  std::map<std::string, double> progress_of;  // by bidder
  std::map<std::string, std::string> broken_because;  // by bidder
  std::size_t robot_count = 2;
  std::vector<std::string> remaining_asked;  // task ids, in order

  Status intact(const Bid& holder, Time, double) override {
    auto it = broken_because.find(holder.bidder);
    if (it == broken_because.end()) return {};
    return Error(ErrorCode::kFailedPrecondition, it->second);
  }
  std::optional<double> progress(const Bid& holder, Time) override {
    auto it = progress_of.find(holder.bidder);
    if (it == progress_of.end()) return std::nullopt;
    return it->second;
  }
  Parameters remaining(const Bid&, const TaskSpec& task) override {
    remaining_asked.push_back(task.id);
    return task.params;
  }
  std::size_t robots() const override { return robot_count; }
};

class TaskSupervisorTest : public ::testing::Test, public test::InProcessFleet {
 protected:
  void SetUp() override { ASSERT_TRUE(loader.load(test::test_plugin_file("test_demands")).ok()); }
  // A robot whose priced_task instances p0, p1, ... each bid `cost`.
  Robot& robot(const std::string& id, double cost, int instances = 1) {
    std::string json = R"({"id": ")" + id + R"(", "resources": {"bandwidth": {"capacity": 100}}, "actions": [)";
    for (int i = 0; i < instances; ++i) {
      json += (i ? ", " : "") + std::string(R"({"name": "p)") + std::to_string(i) +
              R"(", "action": "priced_task", "params": {"cost": )" + std::to_string(cost) + "}}";
    }
    json += "]}";
    return add(test::compose(json, catalog, dir));
  }
  static TaskEntry task(const std::string& id, double at, const std::string& kind = "priced") {
    return TaskEntry{id, kind, at, {}};
  }
  TaskSupervisor supervise(const std::vector<TaskEntry>& tasks, SupervisionSpec spec = {}) {
    return TaskSupervisor(auctioneer, observer, tasks, spec);
  }

  ScriptedObserver observer;
  using State = TaskRecord::State;
};

TEST_F(TaskSupervisorTest, InsertsATaskAtItsTimeAndTheCheapestRobotRunsIt) {
  robot("r1", 5);
  Robot& r2 = robot("r2", 3);
  TaskSupervisor sv = supervise({task("t", 1.0)});
  (void)sv.tick(0.5);
  EXPECT_EQ(sv.records()[0].state, State::kWaiting);
  EXPECT_EQ(*r2.state("p0"), ActionState::kIdle);
  (void)sv.tick(1.0);
  const TaskRecord& r = sv.records()[0];
  ASSERT_EQ(r.state, State::kRunning);
  ASSERT_TRUE(r.holder.has_value());
  EXPECT_EQ(r.holder->bidder, "r2");
  EXPECT_EQ(r.allocations, 1u);
  EXPECT_EQ(*r2.state("p0"), ActionState::kActive);
}

TEST_F(TaskSupervisorTest, RetriesEverySecondWhileNobodyCanBidAndAllocatesOnceARobotCan) {
  TaskSupervisor sv = supervise({task("t", 0.0)});
  (void)sv.tick(0.0);
  EXPECT_EQ(sv.records()[0].state, State::kPending);
  EXPECT_DOUBLE_EQ(sv.records()[0].next_try, 1.0);
  Robot& r1 = robot("r1", 2);  // joins between two retries
  (void)sv.tick(0.5);
  EXPECT_EQ(sv.records()[0].state, State::kPending) << "not retried before its second is up";
  EXPECT_EQ(*r1.state("p0"), ActionState::kIdle);
  (void)sv.tick(1.0);
  EXPECT_EQ(sv.records()[0].state, State::kRunning);
  EXPECT_EQ(sv.records()[0].holder->bidder, "r1");
}

TEST_F(TaskSupervisorTest, CompletesWhenItsHolderReportsDoneAndReleasesTheCoalition) {
  Robot& r1 = robot("r1", 2);
  TaskSupervisor sv = supervise({task("t", 0.0)});
  (void)sv.tick(0.0);
  observer.progress_of["r1"] = 0.5;
  (void)sv.tick(1.0);
  EXPECT_DOUBLE_EQ(sv.records()[0].progress, 0.5);
  EXPECT_FALSE(sv.all_completed());
  observer.progress_of["r1"] = 1.0;
  (void)sv.tick(2.0);
  const TaskRecord& r = sv.records()[0];
  EXPECT_EQ(r.state, State::kCompleted);
  ASSERT_TRUE(r.completed_at.has_value());
  EXPECT_DOUBLE_EQ(*r.completed_at, 2.0);
  EXPECT_TRUE(sv.all_completed());
  EXPECT_EQ(*r1.state("p0"), ActionState::kIdle) << "a finished task releases its coalition";
  EXPECT_TRUE(r1.ledger().holders().empty());
}

TEST_F(TaskSupervisorTest, ABrokenCoalitionReformsOverWhatRemains) {
  robot("r1", 2);
  TaskSupervisor sv = supervise({task("t", 0.0)});
  (void)sv.tick(0.0);
  observer.broken_because["r1"] = "r1/p0 failed";
  (void)sv.tick(0.5);
  const TaskRecord& r = sv.records()[0];
  EXPECT_EQ(observer.remaining_asked, std::vector<std::string>{"t"}) << "re-auctioned over what remains";
  EXPECT_EQ(r.allocations, 2u);
  EXPECT_EQ(r.state, State::kRunning);
}

TEST_F(TaskSupervisorTest, ATaskWithoutProgressIsGivenUpAndTheRobotThatGaveUpIsLeftOut) {
  Robot& r1 = robot("r1", 5);
  Robot& r2 = robot("r2", 3);
  SupervisionSpec spec;
  spec.give_up_after = 2.0;
  TaskSupervisor sv = supervise({task("t", 0.0)}, spec);
  (void)sv.tick(0.0);
  ASSERT_EQ(sv.records()[0].holder->bidder, "r2");
  observer.progress_of["r2"] = 0.3;
  (void)sv.tick(1.0);  // progress: the window starts again
  (void)sv.tick(3.0);  // 2 s without more
  EXPECT_EQ(sv.records()[0].holder->bidder, "r2") << "exactly give_up_after is not yet too long";
  (void)sv.tick(3.5);
  const TaskRecord& r = sv.records()[0];
  EXPECT_EQ(r.gave_up, std::set<std::string>{"r2"});
  ASSERT_TRUE(r.holder.has_value());
  EXPECT_EQ(r.holder->bidder, "r1") << "the robot that gave up does not bid again";
  EXPECT_EQ(*r2.state("p0"), ActionState::kIdle);
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
}

TEST_F(TaskSupervisorTest, WhenEveryRobotGaveATaskUpTheyMayAllTryAgain) {
  robot("r1", 5);
  observer.robot_count = 1;
  SupervisionSpec spec;
  spec.give_up_after = 1.0;
  TaskSupervisor sv = supervise({task("t", 0.0)}, spec);
  (void)sv.tick(0.0);
  (void)sv.tick(1.5);  // r1 gives up; it is the only robot, so it may take the task again
  const TaskRecord& r = sv.records()[0];
  EXPECT_EQ(r.state, State::kRunning);
  EXPECT_EQ(r.holder->bidder, "r1");
  EXPECT_EQ(r.allocations, 2u);
}

TEST_F(TaskSupervisorTest, AMemberLeavingReleasesItsPartAndTheTaskGoesToAnother) {
  Robot& r1 = robot("r1", 5);
  robot("r2", 3);
  TaskSupervisor sv = supervise({task("t", 0.0)});
  (void)sv.tick(0.0);
  ASSERT_EQ(sv.records()[0].holder->bidder, "r2");
  std::vector<std::string> released;
  market.remove("r2");  // r2 leaves the market, then the supervisor hears of it
  (void)sv.robot_leaves("r2", 1.0, [&](const std::string& id) { released.push_back(id); });
  EXPECT_EQ(released, std::vector<std::string>{"t"});
  EXPECT_EQ(sv.records()[0].holder->bidder, "r1");
  EXPECT_EQ(*r1.state("p0"), ActionState::kActive);
}

TEST_F(TaskSupervisorTest, WithoutMultitaskingARobotRunningATaskDoesNotBid) {
  robot("r1", 1, 2);  // the cheaper robot has an idle action for each task: the rule keeps it to one
  robot("r2", 2);
  TaskSupervisor sv = supervise({task("a", 0.0), task("b", 0.0)}, SupervisionSpec{false, 1.0, 0.0, 0.005});
  (void)sv.tick(0.0);
  ASSERT_EQ(sv.records()[0].state, State::kRunning);
  ASSERT_EQ(sv.records()[1].state, State::kRunning);
  EXPECT_NE(sv.records()[0].holder->bidder, sv.records()[1].holder->bidder);
}

// The task service's side: tasks added and cancelled at run time, each step an event.
struct Events {
  std::vector<std::string> seen;  // "<task> <what>: <detail>"
  void operator()(const TaskRecord& r, const TaskEvent& e) {
    EXPECT_EQ(r.spec.id, e.task_id);
    seen.push_back(e.task_id + " " + e.what + ": " + e.detail);
  }
};

TEST_F(TaskSupervisorTest, ATaskAddedAtRunTimeGoesThroughEveryStepAsAnEvent) {
  Robot& r1 = robot("r1", 2);
  TaskSupervisor sv = supervise({});
  Events events;
  sv.on_event(std::ref(events));
  ASSERT_TRUE(sv.add(task("t", 0.0), 5.0).ok());
  EXPECT_DOUBLE_EQ(sv.find("t")->inserted, 5.0) << "a time in the past means now";
  EXPECT_EQ(sv.find("t")->state, State::kWaiting);
  EXPECT_STREQ(state_name(sv.find("t")->state), "pending");
  (void)sv.tick(5.0);
  observer.progress_of["r1"] = 0.05;
  (void)sv.tick(5.5);
  observer.progress_of["r1"] = 0.45;
  (void)sv.tick(6.0);
  observer.progress_of["r1"] = 1.0;
  (void)sv.tick(6.5);
  EXPECT_EQ(events.seen, (std::vector<std::string>{"t submitted: priced", "t allocated: r1/p0", "t running: r1/p0",
                                                   "t progress: 45%", "t completed: r1/p0"}));
  EXPECT_TRUE(r1.ledger().holders().empty());
  EXPECT_FALSE(sv.add(task("t", 0.0), 7.0).ok()) << "an id is never reused";
  EXPECT_FALSE(sv.add(task("", 0.0), 7.0).ok());
}

TEST_F(TaskSupervisorTest, ACancelledTaskReleasesItsCoalitionAndIsNeverAuctionedAgain) {
  Robot& r1 = robot("r1", 2);
  TaskSupervisor sv = supervise({task("t", 0.0), task("later", 9.0)});
  Events events;
  sv.on_event(std::ref(events));
  (void)sv.tick(0.0);
  ASSERT_EQ(*r1.state("p0"), ActionState::kActive);
  ASSERT_TRUE(sv.cancel("t", 1.0, "by the operator").ok());
  EXPECT_EQ(sv.find("t")->state, State::kCancelled);
  EXPECT_EQ(*r1.state("p0"), ActionState::kIdle);
  EXPECT_TRUE(r1.ledger().holders().empty());
  ASSERT_TRUE(sv.cancel("later", 1.0, "not needed").ok()) << "a task not due yet can be cancelled too";
  (void)sv.tick(10.0);
  EXPECT_EQ(*r1.state("p0"), ActionState::kIdle) << "neither is announced again";
  EXPECT_EQ(sv.find("later")->allocations, 0u);
  const Status again = sv.cancel("t", 2.0, "twice");
  EXPECT_EQ(again.error().code(), ErrorCode::kFailedPrecondition);
  EXPECT_NE(again.message().find("cancelled already"), std::string::npos) << again.message();
  EXPECT_EQ(sv.cancel("nope", 2.0, "").error().code(), ErrorCode::kNotFound);
  EXPECT_EQ(events.seen.back(), "later cancelled: not needed");
  EXPECT_NE(task_summary(sv.records())[0].find("cancelled (by the operator)"), std::string::npos);
}

TEST_F(TaskSupervisorTest, ATaskNobodyTakesFailsAfterFailAfterWithTheLastRefusal) {
  SupervisionSpec spec;
  spec.fail_after = 2.0;
  TaskSupervisor sv = supervise({task("t", 0.0)}, spec);
  Events events;
  sv.on_event(std::ref(events));
  (void)sv.tick(0.0);
  (void)sv.tick(1.0);
  EXPECT_EQ(sv.find("t")->state, State::kPending);
  (void)sv.tick(2.0);
  const TaskRecord& r = *sv.find("t");
  EXPECT_EQ(r.state, State::kFailed);
  EXPECT_NE(r.reason.find("nobody took it within 2.0 s"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("no robot on the market"), std::string::npos) << r.reason;
  robot("r1", 2);
  (void)sv.tick(3.0);
  EXPECT_EQ(sv.find("t")->allocations, 0u) << "a failed task is final";
  EXPECT_EQ(events.seen.front(), "t announced: no bid: (no robot on the market)");
  EXPECT_EQ(events.seen.back().rfind("t failed: nobody took it", 0), 0u) << events.seen.back();
}

TEST_F(TaskSupervisorTest, ARestoredRunningTaskIsWatchedAgainAndReauctionedWhenItsCoalitionIsGone) {
  robot("r1", 2);
  TaskSupervisor sv = supervise({});
  TaskRecord kept;
  kept.spec = TaskSpec{"t", "priced", Parameters{}};
  kept.state = State::kRunning;
  kept.holder = Bid{"t", "r1", "p0", {"r1/p0"}, 2.0, "old/1", true};
  kept.allocations = 1;
  ASSERT_TRUE(sv.restore(kept).ok());
  EXPECT_FALSE(sv.restore(kept).ok()) << "one record per id";
  observer.progress_of["r1"] = 1.0;  // it finished while nobody watched
  (void)sv.tick(1.0);
  EXPECT_EQ(sv.find("t")->state, State::kCompleted);
  EXPECT_EQ(sv.find("t")->allocations, 1u) << "re-attached, not auctioned again";

  TaskSupervisor other = supervise({});
  kept.spec.id = "u";
  kept.holder->task_id = "u";
  kept.holder->bidder = "gone";
  ASSERT_TRUE(other.restore(kept).ok());
  observer.broken_because["gone"] = "gone is not on the domain";
  (void)other.tick(1.0);
  EXPECT_EQ(other.find("u")->state, State::kRunning);
  EXPECT_EQ(other.find("u")->holder->bidder, "r1");
  EXPECT_EQ(other.find("u")->allocations, 2u);
}

}  // namespace
}  // namespace comutar
