// SubjectScheduler: subjects computed on worker threads, and the calls they
// post to the caller's thread (runOnCaller), which makes the run's HDF5 calls.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "run/subject_scheduler.h"

namespace {

using jointkin::SubjectScheduler;
using jointkin::SubjectWork;

// Every task a subject posts has run on the caller's thread when takeNext()
// hands over that subject; none runs on a worker.
TEST(SubjectScheduler, ASubjectsCallsRunOnTheCallersThreadBeforeItIsTaken) {
    constexpr std::size_t kSubjects = 40;
    const std::thread::id caller = std::this_thread::get_id();
    std::vector<int> calls(kSubjects, 0);  // written only on the caller's thread
    std::atomic<int> elsewhere{0};
    SubjectScheduler* self = nullptr;
    std::mutex started;
    started.lock();
    SubjectScheduler scheduler(kSubjects, 3, [&](std::size_t k) {
        { std::lock_guard<std::mutex> wait(started); }
        for (int c = 0; c < 3; ++c)
            self->runOnCaller([&, k] {
                if (std::this_thread::get_id() != caller) ++elsewhere;
                ++calls[k];
            });
        auto work = std::make_unique<SubjectWork>();
        work->frames = static_cast<long>(k);
        return work;
    });
    self = &scheduler;
    started.unlock();
    for (std::size_t taken = 0; taken < kSubjects; ++taken) {
        auto [k, work] = scheduler.takeNext();
        EXPECT_EQ(work->frames, static_cast<long>(k));
        EXPECT_EQ(calls[k], 3) << "subject " << k;
        scheduler.release();
    }
    EXPECT_EQ(elsewhere.load(), 0);
}

// A worker that needs a task's result waits on a promise the task keeps (as
// a subject waits for its trial's datasets), and a failure comes back that
// way; the tasks of one worker run in the order posted.
TEST(SubjectScheduler, AWorkerWaitsForItsTaskThroughAPromise) {
    std::vector<std::vector<int>> order(2);  // written only on the caller's thread
    SubjectScheduler* self = nullptr;
    std::mutex started;
    started.lock();
    SubjectScheduler scheduler(2, 2, [&](std::size_t k) {
        { std::lock_guard<std::mutex> wait(started); }
        auto work = std::make_unique<SubjectWork>();
        auto done = std::make_shared<std::promise<void>>();
        for (int c = 1; c <= 3; ++c) self->runOnCaller([&order, k, c] { order[k].push_back(c); });
        self->runOnCaller([k, done] {
            done->set_exception(
                std::make_exception_ptr(std::runtime_error("call " + std::to_string(k))));
        });
        try {
            done->get_future().get();
        } catch (const std::runtime_error& e) {
            work->error = e.what();
        }
        return work;
    });
    self = &scheduler;
    started.unlock();
    for (int taken = 0; taken < 2; ++taken) {
        auto [k, work] = scheduler.takeNext();
        EXPECT_EQ(work->error, "call " + std::to_string(k));
        EXPECT_EQ(order[k], (std::vector<int>{1, 2, 3})) << "subject " << k;
        scheduler.release();
    }
}

// A caller that stops taking results (an error of its own) still runs the
// calls of the subjects being computed while it waits for them: a worker
// waiting on its call would otherwise never return, and the run would hang.
TEST(SubjectScheduler, ACallerThatStopsTakingStillRunsTheWorkersCalls) {
    std::atomic<int> begun{0}, ran{0};
    std::mutex started;
    started.lock();
    {
        SubjectScheduler* self = nullptr;
        SubjectScheduler scheduler(4, 2, [&](std::size_t) {
            ++begun;
            { std::lock_guard<std::mutex> wait(started); }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            auto done = std::make_shared<std::promise<void>>();
            self->runOnCaller([&ran, done] {
                ++ran;
                done->set_value();
            });
            done->get_future().get();  // a worker waiting for its task
            return std::make_unique<SubjectWork>();
        });
        self = &scheduler;
        started.unlock();
        while (begun < 2) std::this_thread::yield();  // both workers are computing
    }  // destroyed without takeNext(): the two subjects begun finish, no new one starts
    EXPECT_EQ(begun.load(), 2);
    EXPECT_EQ(ran.load(), 2);
}

}  // namespace
