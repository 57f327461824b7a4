// Force-included (-include) into every file of the fuzz build by
// scripts/fuzz.sh. clang 14 rejects __builtin_cpu_supports("sha")
// (plugin/src/sha256.cpp: "invalid cpu feature string for builtin"), so the
// fuzz build answers "not supported" to every run-time CPU feature query:
// the library takes its portable SHA-256 and atan2 paths, which is all the
// parsers need. Remove once the library detects SHA with cpuid.
#pragma once
#define __builtin_cpu_supports(feature) 0
