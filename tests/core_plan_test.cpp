// The run's placement of a subject's threads (support/core_plan.h): the CPU
// lists it reads from the kernel, the plan it makes, and that pinning moves a
// thread and gives it back its mask.
#include "support/core_plan.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

namespace jointkin {
namespace {

std::vector<int> listAllowed(pthread_t thread) {
    cpu_set_t set;
    CPU_ZERO(&set);
    pthread_getaffinity_np(thread, sizeof set, &set);
    std::vector<int> cpus;
    for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) cpus.push_back(c);
    return cpus;
}

// Sets JOINTKIN_PIN_THREADS for a scope.
class ForcedPlan {
  public:
    explicit ForcedPlan(const char* value) { setenv("JOINTKIN_PIN_THREADS", value, 1); }
    ~ForcedPlan() { unsetenv("JOINTKIN_PIN_THREADS"); }
};

TEST(CorePlan, ReadsTheKernelsCpuLists) {
    EXPECT_EQ(CorePlan::parseCpuList("0"), std::vector<int>{0});
    EXPECT_EQ(CorePlan::parseCpuList("0-1"), (std::vector<int>{0, 1}));
    EXPECT_EQ(CorePlan::parseCpuList("0-2,8,10-11"), (std::vector<int>{0, 1, 2, 8, 10, 11}));
    for (const char* bad : {"", "a", "1-", "-1", "3-1", "1--2", "0,,1", "1-2-3"})
        EXPECT_TRUE(CorePlan::parseCpuList(bad).empty()) << bad;
}

TEST(CorePlan, OneThreadOrTurnedOffMakesNoPlan) {
    {
        const ForcedPlan on("1");
        EXPECT_TRUE(CorePlan::make(1).empty());
    }
    const ForcedPlan off("0");
    const CorePlan plan = CorePlan::make(2);
    EXPECT_TRUE(plan.empty());
    EXPECT_EQ(plan.home(), -1);
    EXPECT_EQ(plan.side(0), -1);
    const std::vector<int> before = listAllowed(pthread_self());
    plan.pinSelf(0);  // does nothing
    EXPECT_EQ(listAllowed(pthread_self()), before);
}

TEST(CorePlan, PinsThreadsToHomeAndSideAndGivesTheMaskBack) {
    const std::vector<int> allowed = listAllowed(pthread_self());
    if (allowed.size() < 2) GTEST_SKIP() << "one CPU allowed: no plan to make";
    const ForcedPlan on("1");
    const CorePlan plan = CorePlan::make(2);
    ASSERT_FALSE(plan.empty());
    EXPECT_NE(plan.home(), plan.side(0));
    EXPECT_EQ(plan.side(0), plan.side(1));  // the second worker shares the digest's core
    for (int cpu : {plan.home(), plan.side(0)})
        EXPECT_NE(std::find(allowed.begin(), allowed.end(), cpu), allowed.end()) << cpu;
    {
        PlacedThread placed(plan);
        placed.moveTo(plan.home());
        EXPECT_EQ(listAllowed(pthread_self()), std::vector<int>{plan.home()});
        EXPECT_EQ(sched_getcpu(), plan.home());
        // A thread started from here inherits home; pinned from here, it runs on the side.
        std::vector<int> seen;
        std::thread worker([&] { seen = listAllowed(pthread_self()); });
        worker.join();
        EXPECT_EQ(seen, std::vector<int>{plan.home()});
        int ranOn = -1;
        std::vector<int> sideMask;
        std::thread side([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));  // pinned meanwhile
            ranOn = sched_getcpu();
            sideMask = listAllowed(pthread_self());
        });
        plan.pin(side.native_handle(), plan.side(0));
        side.join();
        EXPECT_EQ(ranOn, plan.side(0));
        EXPECT_EQ(sideMask, std::vector<int>{plan.side(0)});
    }
    EXPECT_EQ(listAllowed(pthread_self()), allowed);  // given back as the placement goes
}

TEST(CorePlan, TakesNoMoreCpusThanThreads) {
    const std::vector<int> allowed = listAllowed(pthread_self());
    if (allowed.size() < 2) GTEST_SKIP() << "one CPU allowed: no plan to make";
    const ForcedPlan on("1");
    const CorePlan plan = CorePlan::make(64);
    ASSERT_FALSE(plan.empty());
    // Worker k takes the side CPUs in turn: every one of them, each once per round.
    std::vector<int> sides;
    for (int k = 1; k < static_cast<int>(allowed.size()); ++k) sides.push_back(plan.side(k));
    std::sort(sides.begin(), sides.end());
    EXPECT_EQ(std::adjacent_find(sides.begin(), sides.end()), sides.end());
    EXPECT_EQ(std::find(sides.begin(), sides.end(), plan.home()), sides.end());
    EXPECT_EQ(plan.side(static_cast<int>(allowed.size())), plan.side(1));
}

}  // namespace
}  // namespace jointkin
