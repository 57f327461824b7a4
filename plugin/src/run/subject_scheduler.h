// The bounded worker pool of a run: subjects computed on worker threads,
// their results taken one at a time by the one thread that writes HDF5.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "run/subject_pipeline.h"

namespace jointkin {

/// Computes subjects 0 .. count-1 with `compute` on `jobs` threads. The
/// caller takes each result with takeNext(), in the order they finish, and
/// calls release() once it is done with it (written and freed). At most
/// `jobs` subjects are computed at once (one a thread) and at most `jobs`
/// more wait to be released, which bounds the memory a run holds (a finished
/// subject keeps its time column and static trial, not its markers). The
/// room for finished ones lets a thread start its next subject without
/// waiting for the caller to be scheduled and take the last one: on a busy
/// machine that wait was most of a worker's time.
class SubjectScheduler {
  public:
    using Compute = std::function<std::unique_ptr<SubjectWork>(std::size_t subject)>;

    /// Starts `jobs` (>= 1) threads.
    SubjectScheduler(std::size_t count, int jobs, Compute compute);
    /// Lets the threads finish the subjects they are computing, starts no
    /// more, and joins them.
    ~SubjectScheduler();
    SubjectScheduler(const SubjectScheduler&) = delete;
    SubjectScheduler& operator=(const SubjectScheduler&) = delete;

    /// Blocks until a subject is computed: its index and its work. While it
    /// waits it runs the tasks of runOnCaller(), every one posted before the
    /// subject it returns was done.
    std::pair<std::size_t, std::unique_ptr<SubjectWork>> takeNext();
    /// The caller is done with one taken result: another subject may start.
    void release();

    /// From a worker: runs `task` on the thread that calls takeNext(), in
    /// the order posted, and returns at once; `task` must not throw (it
    /// catches what it must report). A worker that needs a task's result
    /// waits for it itself, e.g. on a promise the task keeps. The run writes
    /// HDF5 this way: its calls then stay on one thread (docs/data-path.md).
    void runOnCaller(std::function<void()> task);

  private:
    void work();
    void runTasks(std::unique_lock<std::mutex>& lock);

    std::size_t count_;
    int jobs_;
    Compute compute_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::pair<std::size_t, std::unique_ptr<SubjectWork>>> ready_;
    std::deque<std::function<void()>> tasks_;  // for the caller's thread
    int working_ = 0;                          // worker threads not yet returned
    std::size_t next_ = 0;
    int inFlight_ = 0;
    std::vector<std::thread> workers_;
};

}  // namespace jointkin
