// swarm_dds::applySchedPolicy: the policy a lockstep client sets before its participant
// exists must reach every thread Fast DDS creates for it (else the option does nothing).
#include <dirent.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "swarm_dds/bus.hpp"
#include "swarm_dds/scheduling.hpp"

namespace {

std::set<pid_t> threadsOfThisProcess() {
  std::set<pid_t> out;
  DIR* d = opendir("/proc/self/task");
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] != '.') out.insert(static_cast<pid_t>(std::stoi(e->d_name)));
  }
  closedir(d);
  return out;
}

}  // namespace

TEST(SchedPolicy, ParsesTheThreeNamesAndRejectsOthers) {
  swarm_dds::SchedPolicy p = swarm_dds::SchedPolicy::kOther;
  std::string error;
  ASSERT_TRUE(swarm_dds::parseSchedPolicy("batch", p, error));
  EXPECT_EQ(p, swarm_dds::SchedPolicy::kBatch);
  ASSERT_TRUE(swarm_dds::parseSchedPolicy("idle", p, error));
  EXPECT_EQ(p, swarm_dds::SchedPolicy::kIdle);
  EXPECT_STREQ(swarm_dds::schedPolicyName(p), "idle");
  ASSERT_TRUE(swarm_dds::parseSchedPolicy("other", p, error));
  EXPECT_EQ(p, swarm_dds::SchedPolicy::kOther);
  EXPECT_FALSE(swarm_dds::parseSchedPolicy("fifo", p, error));
  EXPECT_NE(error.find("fifo"), std::string::npos) << error;
  EXPECT_FALSE(swarm_dds::applySchedPolicy(std::string("Batch"), error));
}

// The observer's policy (swarm_run gives swarm_view `idle` in lockstep) reaches the kernel.
TEST(SchedPolicy, IdleIsAppliedToTheCallingThread) {
  int policy = -1;
  bool applied = false;
  std::string error;
  std::thread t([&] {
    applied = swarm_dds::applySchedPolicy(std::string("idle"), error);
    policy = sched_getscheduler(0);
  });
  t.join();
  ASSERT_TRUE(applied) << error;
  EXPECT_EQ(policy, SCHED_IDLE);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);  // the other threads keep theirs
}

TEST(SchedPolicy, ParticipantThreadsInheritBatchAndOtherThreadsKeepTheirs) {
  const std::set<pid_t> before = threadsOfThisProcess();
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  int own_policy = -1;
  std::set<pid_t> dds_threads;
  std::set<int> dds_policies;
  std::string error;
  bool applied = false;
  // A thread of its own plays the client's main(): the test process keeps SCHED_OTHER.
  std::thread client([&] {
    applied = swarm_dds::applySchedPolicy(swarm_dds::SchedPolicy::kBatch, error);
    own_policy = sched_getscheduler(0);
    const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
    swarm_dds::ParticipantOptions po;
    po.name = "sched_test";
    po.domain_id = 93;
    swarm_dds::Bus bus(po);
    auto reader = bus.reader<swarm_msgs::msg::UavState>([](const auto&, const auto&) {});
    for (pid_t tid : threadsOfThisProcess()) {
      if (before.count(tid) || tid == self) continue;
      dds_threads.insert(tid);
      dds_policies.insert(sched_getscheduler(tid));
    }
  });
  client.join();
  ASSERT_TRUE(applied) << error;
  EXPECT_EQ(own_policy, SCHED_BATCH);
  ASSERT_GE(dds_threads.size(), 2u) << "the participant started no threads?";
  EXPECT_EQ(dds_policies, std::set<int>{SCHED_BATCH});
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);  // the rest of the process is untouched
}
