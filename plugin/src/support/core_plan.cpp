// Placing a subject's threads on cores where the kernel would not.
#include "support/core_plan.h"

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
        if (b < a || b >= CPU_SETSIZE) return {};
        for (int c = a; c <= b; ++c) cpus.push_back(c);
    }
    return cpus;
}

CorePlan CorePlan::make(int threads) {
    CorePlan plan;
    const char* forced = std::getenv("JOINTKIN_PIN_THREADS");
    const bool force = forced && std::strcmp(forced, "1") == 0;
    if (threads < 2 || (forced && std::strcmp(forced, "0") == 0)) return plan;
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return plan;
    const int home = sched_getcpu();
    if (home < 0 || home >= CPU_SETSIZE || !CPU_ISSET(home, &allowed)) return plan;
    std::vector<int> cpus{home};
    for (int c = 0; c < CPU_SETSIZE && static_cast<int>(cpus.size()) < threads; ++c)
        if (c != home && CPU_ISSET(c, &allowed)) cpus.push_back(c);
    if (cpus.size() < 2) return plan;
    if (!force && listsSharedCache(home, cpus[1])) return plan;
    plan.cpus_ = std::move(cpus);
    plan.allowed_ = allowed;
    return plan;
}

int CorePlan::side(int index) const {
    if (empty()) return -1;
    return cpus_[index > 0 ? static_cast<size_t>(index) % cpus_.size() : 1];
}

void CorePlan::pin(pthread_t thread, int cpu) const {
    if (empty()) return;
    cpu_set_t mask;
    if (cpu < 0) {
        mask = allowed_;
    } else {
        CPU_ZERO(&mask);
        CPU_SET(cpu, &mask);
    }
    pthread_setaffinity_np(thread, sizeof mask, &mask);  // refused: stays where it is
}

}  // namespace jointkin
