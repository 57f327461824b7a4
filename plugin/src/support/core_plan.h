// Which core each thread of a subject runs on, on a machine whose kernel
// cannot tell (docs/data-path.md, "Eighth pass").
//
// Linux wakes a thread on an idle core only among the cores that share a
// cache with the one it woke on. A guest that reports no caches (no
// /sys/devices/system/cpu/cpuN/cache) shares none, so a woken thread queues
// behind a busy one while the other core idles: in three of four 1 M-frame
// runs traced, one core idled 7-18 ms of about 75. There, the run places
// its threads itself: the subject's thread on the CPU the run's thread was
// on when the plan was made ("home"); the trial's digest, the cluster check
// and the second block worker on another ("side"), and in a batch the run's
// thread (its HDF5 calls) too.
#pragma once

#include <pthread.h>

#include <string>
#include <vector>

namespace jointkin {

/// The largest CPU number the plan handles (and the kernel's lists may name).
constexpr int kMaxCpus = 1 << 20;

/// The CPUs the calling thread may run on (its affinity mask), in order;
/// empty when the mask cannot be read.
std::vector<int> listAllowedCpus();

/// Names the calling thread for `top -H`, `perf` and debuggers (its first 15
/// characters): "jk-digest", "jk-subject", "jk-block1", ... A name refused
/// leaves the process's own.
void nameThisThread(const std::string& name);

class CorePlan {
  public:
    /// No plan: every call does nothing.
    CorePlan() = default;

    /// A plan for a subject of `threads` threads, from the CPUs the calling
    /// thread may run on: the one it runs on, then the others in order.
    /// Empty when `threads` < 2, fewer than two CPUs are allowed, or the
    /// caller's CPU lists a cache it shares with the next one (the kernel
    /// then finds idle cores itself). The environment variable
    /// JOINTKIN_PIN_THREADS=1 makes a plan wherever two CPUs are allowed,
    /// =0 never.
    static CorePlan make(int threads);

    bool empty() const { return cpus_.empty(); }
    /// The CPUs of the plan: at most `threads`, home first.
    int countCpus() const { return static_cast<int>(cpus_.size()); }
    int home() const { return empty() ? -1 : cpus_.front(); }
    /// The CPU of thread `index`: 0 for the digest and the check (the first
    /// CPU after home); k for block worker k, the subject's thread being
    /// worker 0 on home, so that the workers take the plan's CPUs in turn
    /// (more workers than CPUs share them evenly, as the kernel would).
    int side(int index) const;

    /// Keeps `thread` to CPU `cpu`, or to the mask the plan was made with for
    /// -1. A thread not yet running is moved before it runs. Does nothing
    /// for an empty plan; a refusal (a CPU taken away meanwhile) leaves the
    /// thread where it is: the plan is about speed, not results.
    void pin(pthread_t thread, int cpu) const;
    /// pin() for the calling thread.
    void pinSelf(int cpu) const { pin(pthread_self(), cpu); }

    /// The CPU numbers of a kernel CPU list such as "0-3,8,10-11"; empty
    /// for text that is not one.
    static std::vector<int> parseCpuList(const std::string& text);

  private:
    std::vector<int> cpus_;     // home first
    std::vector<int> allowed_;  // the mask when made, which restores a thread
};

/// Moves the calling thread between the plan's CPUs, and gives it the mask
/// the plan was made with when it goes (an exception included), or
/// `restoreTo`'s CPU.
class PlacedThread {
  public:
    explicit PlacedThread(const CorePlan& plan, int restoreTo = -1)
        : plan_(plan), restoreTo_(restoreTo) {}
    ~PlacedThread() {
        if (moved_) plan_.pinSelf(restoreTo_);
    }
    PlacedThread(const PlacedThread&) = delete;
    PlacedThread& operator=(const PlacedThread&) = delete;

    void moveTo(int cpu) {
        plan_.pinSelf(cpu);
        moved_ = !plan_.empty();
    }

  private:
    const CorePlan& plan_;
    const int restoreTo_;
    bool moved_ = false;
};

}  // namespace jointkin
