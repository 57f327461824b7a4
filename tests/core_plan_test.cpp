// The run's placement of a subject's threads (support/core_plan.h): the CPU
// lists it reads from the kernel, the plan it makes, and that pinning moves a
// thread and gives it back its mask.
#include "support/core_plan.h"

#include "jointkin/run.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>

#include <algorithm>
#include <future>
#include <string>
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

// Sets JOINTKIN_PIN_THREADS for a scope, then puts back what was there.
class ForcedPlan {
  public:
    explicit ForcedPlan(const char* value) {
        if (const char* was = getenv("JOINTKIN_PIN_THREADS")) earlier_ = was;
        setenv("JOINTKIN_PIN_THREADS", value, 1);
    }
    ~ForcedPlan() {
        if (earlier_.empty())
            unsetenv("JOINTKIN_PIN_THREADS");
        else
            setenv("JOINTKIN_PIN_THREADS", earlier_.c_str(), 1);
    }

  private:
    std::string earlier_;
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
        std::promise<void> pinned;
        std::thread side([&, isPinned = pinned.get_future()] {
            isPinned.wait();
            ranOn = sched_getcpu();
            sideMask = listAllowed(pthread_self());
        });
        plan.pin(side.native_handle(), plan.side(0));
        pinned.set_value();
        side.join();
        EXPECT_EQ(ranOn, plan.side(0));
        EXPECT_EQ(sideMask, std::vector<int>{plan.side(0)});
    }
    EXPECT_EQ(listAllowed(pthread_self()), allowed);  // given back as the placement goes
}

TEST(CorePlan, TakesNoMoreCpusThanThreadsAndSharesThemEvenly) {
    const std::vector<int> allowed = listAllowed(pthread_self());
    if (allowed.size() < 2) GTEST_SKIP() << "one CPU allowed: no plan to make";
    const ForcedPlan on("1");
    // Two threads: home and one other CPU, whatever the machine has.
    const CorePlan two = CorePlan::make(2);
    ASSERT_EQ(two.countCpus(), 2);
    for (int k = 0; k < 8; k += 2) {
        EXPECT_EQ(two.side(k + 1), two.side(0)) << k + 1;  // the odd workers beside the digest
        if (k > 0) {
            EXPECT_EQ(two.side(k), two.home()) << k;  // the even ones with the caller
        }
    }
    // As many threads as CPUs: workers 0 (the caller) to n - 1 on n CPUs,
    // each once; the digest with worker 1.
    const int n = static_cast<int>(std::min<size_t>(allowed.size(), 64));
    const CorePlan all = CorePlan::make(n);
    ASSERT_EQ(all.countCpus(), n);
    std::vector<int> cpus{all.home()};
    for (int k = 1; k < n; ++k) cpus.push_back(all.side(k));
    std::sort(cpus.begin(), cpus.end());
    EXPECT_EQ(std::adjacent_find(cpus.begin(), cpus.end()), cpus.end());
    for (int cpu : cpus)
        EXPECT_NE(std::find(allowed.begin(), allowed.end(), cpu), allowed.end()) << cpu;
    EXPECT_EQ(all.side(0), all.side(1));
    EXPECT_EQ(all.side(n), all.home());
    EXPECT_EQ(all.side(n + 1), all.side(1));
}

TEST(CorePlan, TheRunsDefaultThreadsAreTheCpusItMayUse) {
    // A Slurm allocation, taskset or a cpuset: the mask, not the machine.
    const std::vector<int> allowed = listAllowed(pthread_self());
    ASSERT_FALSE(allowed.empty()) << "a mask larger than cpu_set_t: not read here";
    EXPECT_EQ(countUsableCores(), static_cast<int>(allowed.size()));
    EXPECT_EQ(RunOptions().threads, static_cast<int>(allowed.size()));
    cpu_set_t one, all;
    CPU_ZERO(&one);
    CPU_SET(allowed.front(), &one);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof all, &all), 0);
    ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof one, &one), 0);
    const int usable = countUsableCores();
    const int threads = RunOptions().threads;
    ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof all, &all), 0);
    EXPECT_EQ(usable, 1);
    EXPECT_EQ(threads, 1);
}

}  // namespace
}  // namespace jointkin
