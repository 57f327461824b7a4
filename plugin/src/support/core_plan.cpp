// Placing a subject's threads on cores where the kernel would not.
#include "support/core_plan.h"

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace jointkin {
namespace {

// Whether the kernel lists a cache of `cpu` that `other` shares: then it
// looks for an idle core among the two when it wakes a thread.
bool listsSharedCache(int cpu, int other) {
    const std::string base = "/sys/devices/system/cpu/cpu" + std::to_string(cpu) + "/cache/index";
    for (int index = 0; index < 16; ++index) {
        std::ifstream in(base + std::to_string(index) + "/shared_cpu_list");
        if (!in) return false;  // the levels are numbered from 0 without gaps
        std::string text;
        std::getline(in, text);
        for (int shared : CorePlan::parseCpuList(text))
            if (shared == other) return true;
    }
    return false;
}

}  // namespace

std::vector<int> CorePlan::parseCpuList(const std::string& text) {
    std::vector<int> cpus;
    std::istringstream in(text);
    std::string range;
    while (std::getline(in, range, ',')) {
        if (range.empty() || range.find_first_not_of("0123456789-") != std::string::npos) return {};
        const size_t dash = range.find('-');
        const std::string first = range.substr(0, dash);
        const std::string last = dash == std::string::npos ? first : range.substr(dash + 1);
        if (first.empty() || last.empty() || last.find('-') != std::string::npos) return {};
        const int a = std::atoi(first.c_str()), b = std::atoi(last.c_str());
        if (b < a || b >= kMaxCpus) return {};
        for (int c = a; c <= b; ++c) cpus.push_back(c);
    }
    return cpus;
}

std::vector<int> listAllowedCpus() {
    // A mask as large as the kernel's: it refuses one smaller than its own
    // count of CPUs (EINVAL), which a host of more than 1024 has.
    for (int size = CPU_SETSIZE; size <= kMaxCpus; size *= 2) {
        cpu_set_t* set = CPU_ALLOC(size);
        if (!set) return {};
        const size_t bytes = CPU_ALLOC_SIZE(size);
        CPU_ZERO_S(bytes, set);
        const bool read = sched_getaffinity(0, bytes, set) == 0;
        const bool tooSmall = !read && errno == EINVAL;
        std::vector<int> cpus;
        for (int c = 0; read && c < size; ++c)
            if (CPU_ISSET_S(c, bytes, set)) cpus.push_back(c);
        CPU_FREE(set);
        if (!tooSmall) return cpus;
    }
    return {};
}

CorePlan CorePlan::make(int threads) {
    CorePlan plan;
    const char* forced = std::getenv("JOINTKIN_PIN_THREADS");
    const bool force = forced && std::strcmp(forced, "1") == 0;
    if (threads < 2 || (forced && std::strcmp(forced, "0") == 0)) return plan;
    std::vector<int> allowed = listAllowedCpus();
    const int home = sched_getcpu();
    if (std::find(allowed.begin(), allowed.end(), home) == allowed.end()) return plan;
    std::vector<int> cpus{home};
    for (size_t i = 0; i < allowed.size() && static_cast<int>(cpus.size()) < threads; ++i)
        if (allowed[i] != home) cpus.push_back(allowed[i]);
    if (cpus.size() < 2) return plan;
    if (!force && listsSharedCache(home, cpus[1])) return plan;
    plan.cpus_ = std::move(cpus);
    plan.allowed_ = std::move(allowed);
    return plan;
}

void nameThisThread(const std::string& name) {
    pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());  // refused: keeps its name
}

int CorePlan::side(int index) const {
    if (empty()) return -1;
    return cpus_[index > 0 ? static_cast<size_t>(index) % cpus_.size() : 1];
}

void CorePlan::pin(pthread_t thread, int cpu) const {
    if (empty()) return;
    const std::vector<int> one{cpu};
    const std::vector<int>& cpus = cpu < 0 ? allowed_ : one;
    const int size = *std::max_element(cpus.begin(), cpus.end()) + 1;
    cpu_set_t* set = CPU_ALLOC(size);
    if (!set) return;
    const size_t bytes = CPU_ALLOC_SIZE(size);
    CPU_ZERO_S(bytes, set);
    for (int c : cpus) CPU_SET_S(c, bytes, set);
    pthread_setaffinity_np(thread, bytes, set);  // refused: stays where it is
    CPU_FREE(set);
}

}  // namespace jointkin
