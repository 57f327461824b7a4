// The bounded worker pool of a run.
#include "run/subject_scheduler.h"

#include <string>

#include "support/core_plan.h"

namespace jointkin {

SubjectScheduler::SubjectScheduler(std::size_t count, int jobs, Compute compute)
    : count_(count), jobs_(jobs), compute_(std::move(compute)) {
    working_ = jobs_;
    for (int w = 0; w < jobs_; ++w)
        workers_.emplace_back([this, w] {
            nameThisThread("jk-subject" + (jobs_ > 1 ? std::to_string(w + 1) : std::string()));
            work();
        });
}

SubjectScheduler::~SubjectScheduler() {
    // No new subject starts; the ones being computed may still post tasks
    // (and wait for them), so they are run here until every worker is done.
    std::unique_lock<std::mutex> lock(mutex_);
    next_ = count_;
    changed_.notify_all();
    for (;;) {
        runTasks(lock);
        if (working_ == 0) break;
        changed_.wait(lock, [&] { return working_ == 0 || !tasks_.empty(); });
    }
    lock.unlock();
    for (std::thread& t : workers_) t.join();
}

void SubjectScheduler::work() {
    for (;;) {
        std::size_t k;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait(lock, [&] { return next_ >= count_ || inFlight_ < 2 * jobs_; });
            if (next_ >= count_) {
                --working_;
                changed_.notify_all();
                return;
            }
            k = next_++;
            ++inFlight_;
        }
        std::unique_ptr<SubjectWork> result = compute_(k);
        std::lock_guard<std::mutex> lock(mutex_);
        ready_.emplace_back(k, std::move(result));
        changed_.notify_all();
    }
}

void SubjectScheduler::runTasks(std::unique_lock<std::mutex>& lock) {
    while (!tasks_.empty()) {
        std::function<void()> task = std::move(tasks_.front());
        tasks_.pop_front();
        lock.unlock();
        task();
        lock.lock();
    }
}

std::pair<std::size_t, std::unique_ptr<SubjectWork>> SubjectScheduler::takeNext() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        runTasks(lock);
        if (!ready_.empty()) break;
        changed_.wait(lock, [&] { return !ready_.empty() || !tasks_.empty(); });
    }
    std::pair<std::size_t, std::unique_ptr<SubjectWork>> item = std::move(ready_.front());
    ready_.pop_front();
    return item;
}

void SubjectScheduler::runOnCaller(std::function<void()> task) {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(task));
    changed_.notify_all();
}

void SubjectScheduler::release() {
    std::lock_guard<std::mutex> lock(mutex_);
    --inFlight_;
    changed_.notify_all();
}

}  // namespace jointkin
