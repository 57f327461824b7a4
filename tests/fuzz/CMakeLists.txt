# libFuzzer targets, one per parser: fuzz_c3d, fuzz_trc, fuzz_csv, fuzz_mat,
# fuzz_model_xml, fuzz_setup_xml. Built only with -DJOINTKIN_BUILD_FUZZERS=ON and clang++.
# The library itself must be instrumented too, which this file cannot do
# without touching the library's CMake: configure with
#   CMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined"
# as scripts/fuzz.sh does (it also runs the targets and reports).
#
# Tests (label "fuzz"): fuzz_seed_corpora builds the seed corpora in
# ${CMAKE_CURRENT_BINARY_DIR}/corpora, then fuzz_<target>_smoke runs each
# target from those seeds for JOINTKIN_FUZZ_SMOKE_RUNS inputs with a fixed
# seed (so a failure repeats), at most 120 s; any crash, leak, timeout,
# out-of-memory or sanitizer report fails the test.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "JOINTKIN_BUILD_FUZZERS needs clang++ (libFuzzer); "
                      "configure with -DCMAKE_CXX_COMPILER=clang++ or use scripts/fuzz.sh")
endif()

set(JOINTKIN_FUZZ_SMOKE_RUNS 2000 CACHE STRING "Inputs per target of the fuzz smoke tests")
set(JOINTKIN_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_library(jointkin_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(jointkin_fuzz_support PUBLIC jointkin PRIVATE jointkin_warnings)
target_compile_options(jointkin_fuzz_support PRIVATE -fsanitize=address,undefined,fuzzer-no-link
                       -fno-sanitize-recover=undefined)

set(JOINTKIN_FUZZ_TARGETS c3d trc csv mat model_xml setup_xml)
foreach(name IN LISTS JOINTKIN_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE ${JOINTKIN_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE ${JOINTKIN_FUZZ_FLAGS})
  target_link_libraries(fuzz_${name} PRIVATE jointkin_fuzz_support jointkin jointkin_warnings)
endforeach()
# The setup target links models/ and examples/ of this checkout into its work folder.
target_compile_definitions(fuzz_setup_xml PRIVATE JOINTKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Seeds are made at run time from the sample files (tests/data/c3d, examples/,
# models/, config/); what fuzzing grew from them is committed in corpus/.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE jointkin PkgConfig::MATIO jointkin_warnings)
set(fuzz_executables fuzz_make_seeds)
foreach(name IN LISTS JOINTKIN_FUZZ_TARGETS)
  list(APPEND fuzz_executables fuzz_${name})
endforeach()
# `make jointkin_fuzzers` builds the targets and the seed maker.
add_custom_target(jointkin_fuzzers DEPENDS ${fuzz_executables})

set(corpora ${CMAKE_CURRENT_BINARY_DIR}/corpora)
add_test(NAME fuzz_seed_corpora
         COMMAND fuzz_make_seeds ${PROJECT_SOURCE_DIR} ${corpora})
set_tests_properties(fuzz_seed_corpora PROPERTIES FIXTURES_SETUP fuzz_corpora LABELS fuzz)
# The smoke runs start from the made seeds and from the committed regression
# corpus, tests/fuzz/corpus/<target>/: the inputs that long fuzzing runs found
# to reach new code (merged in by `FUZZ_SAVE_CORPUS=1 scripts/fuzz.sh`), and
# the reproducers of every bug found so far. libFuzzer runs every file of the
# corpus first, so each of them is a regression test here.
foreach(name IN LISTS JOINTKIN_FUZZ_TARGETS)
  set(committed ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(NOT IS_DIRECTORY ${committed})
    set(committed "")
  endif()
  add_test(NAME fuzz_${name}_smoke
           COMMAND fuzz_${name} -runs=${JOINTKIN_FUZZ_SMOKE_RUNS} -max_total_time=120 -seed=1
                   -timeout=10 -rss_limit_mb=2048
                   -dict=${corpora}/${name}.dict -artifact_prefix=${corpora}/smoke/${name}-
                   ${corpora}/smoke/${name} ${corpora}/seeds/${name} ${committed})
  set_tests_properties(fuzz_${name}_smoke PROPERTIES FIXTURES_REQUIRED fuzz_corpora LABELS fuzz
                       TIMEOUT 600)
endforeach()
