// The bounded worker pool of a run.
#include "run/subject_scheduler.h"

namespace jointkin {

SubjectScheduler::SubjectScheduler(std::size_t count, int jobs, Compute compute)
    : count_(count), jobs_(jobs), compute_(std::move(compute)) {
    for (int w = 0; w < jobs_; ++w) workers_.emplace_back([this] { work(); });
}

SubjectScheduler::~SubjectScheduler() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        next_ = count_;
        changed_.notify_all();
    }
    for (std::thread& t : workers_) t.join();
}

void SubjectScheduler::work() {
    for (;;) {
        std::size_t k;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait(lock, [&] { return next_ >= count_ || inFlight_ < 2 * jobs_; });
            if (next_ >= count_) return;
            k = next_++;
            ++inFlight_;
        }
        std::unique_ptr<SubjectWork> result = compute_(k);
        std::lock_guard<std::mutex> lock(mutex_);
        ready_.emplace_back(k, std::move(result));
        changed_.notify_all();
    }
}

std::pair<std::size_t, std::unique_ptr<SubjectWork>> SubjectScheduler::takeNext() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !ready_.empty(); });
    std::pair<std::size_t, std::unique_ptr<SubjectWork>> item = std::move(ready_.front());
    ready_.pop_front();
    return item;
}

void SubjectScheduler::release() {
    std::lock_guard<std::mutex> lock(mutex_);
    --inFlight_;
    changed_.notify_all();
}

}  // namespace jointkin
