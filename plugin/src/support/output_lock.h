// An advisory lock per output file: `OUT.lock` beside it, held with flock()
// for as long as a run or a merge writes OUT, and holding "pid host" of its
// holder so a second run can say who has it (docs/output-safety.md).
#pragma once

#include <atomic>
#include <functional>
#include <string>

namespace jointkin {

class OutputLock {
  public:
    /// What waiting prints once, naming the holder; nullptr: refuse instead.
    using OnWait = std::function<void(const std::string& message)>;

    /// Takes the lock of `output`. When another process holds it: throws Error
    /// naming `output` and that process (pid and host), or, with `onWait`,
    /// tells it and blocks until the lock is free or a signal sets `stop`
    /// (then an Error saying nothing was done). An Error naming the lock file
    /// when it cannot be made (the folder is checked before).
    explicit OutputLock(const std::string& output, const OnWait& onWait = nullptr,
                        const std::atomic<int>* stop = nullptr);
    /// Removes the lock file and releases the lock.
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

    /// `output` + ".lock".
    static std::string makeLockPath(const std::string& output);

  private:
    std::string path_;
    int fd_ = -1;
};

}  // namespace jointkin
