find_package(GTest REQUIRED)
# Debian's python3 carries numpy/h5py/scipy; prefer it over any other python3 on PATH.
find_program(JOINTKIN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT JOINTKIN_PYTHON)
  find_program(JOINTKIN_PYTHON NAMES python3)
endif()

add_library(jointkin_test_support STATIC support/test_support.cpp)
target_include_directories(jointkin_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointkin_test_support PUBLIC jointkin GTest::gtest PRIVATE jointkin_warnings)
target_compile_definitions(jointkin_test_support PUBLIC
  JOINTKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  JOINTKIN_CLI_PATH="$<TARGET_FILE:jointkin_cli>")
add_dependencies(jointkin_test_support jointkin_cli)
# Reading result files with the HDF5 C API, independently of jointkin's writer.
add_library(jointkin_test_h5 STATIC support/h5_reader.cpp)
target_link_libraries(jointkin_test_h5 PUBLIC jointkin_test_support ${HDF5_C_LIBRARIES}
                      PRIVATE jointkin_warnings)
target_include_directories(jointkin_test_h5 SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})

set(JOINTKIN_UNIT_TESTS
  rotation_sequence_test
  frames_test
  frame_columns_test
  model_xml_test
  kinematics_test
  mat_reader_test
  mat_mapped_trial_test
  angle_summary_test
  trc_reader_test
  c3d_reader_test
  result_file_test
  checksum_test
  cli_test
  csv_reader_test
  trial_summary_test
  static_checks_test
  csv_writer_test
  trial_import_test
  formats_test
  inspect_test
  signal_test
  model_language_test
  registry_test
  setup_test
  extension_test
  cgm_test
  cgm_frame_test
  cgm_trial_test
  three_marker_frame_test
  tracked_frame_test
  hip_joint_centre_test
  subject_scheduler_test
  core_plan_test
  array_memory_test
)
include(GoogleTest)
foreach(test_name IN LISTS JOINTKIN_UNIT_TESTS)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE jointkin_test_support GTest::gtest_main
                        jointkin_warnings)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${test_name}."
                       PROPERTIES ENVIRONMENT "JOINTKIN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endforeach()
# The suites whose code takes another path on a processor without AVX-512 or
# without AVX2 (the kernel's vector loops, atan2, the mapped reader's
# scaling, XXH3) run once more with those paths capped (JOINTKIN_CPU,
# support/bulk_math.h), so a machine that has them tests the others too.
foreach(cap IN ITEMS baseline avx2)
  foreach(test_name IN ITEMS frame_columns_test frames_test checksum_test mat_mapped_trial_test
                             kinematics_test model_language_test)
    add_test(NAME ${test_name}_cpu_${cap} COMMAND ${test_name})
    set_tests_properties(${test_name}_cpu_${cap} PROPERTIES ENVIRONMENT
      "JOINTKIN_CPU=${cap};JOINTKIN_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp/cpu_${cap}")
  endforeach()
endforeach()
add_subdirectory(extension)
foreach(variant IN ITEMS ok wrong_version throws)
  add_dependencies(extension_test jointkin_test_extension_${variant})
  target_compile_definitions(extension_test PRIVATE
    JOINTKIN_TEST_EXTENSION_${variant}="$<TARGET_FILE:jointkin_test_extension_${variant}>")
endforeach()
# frame_columns_test checks a private unit of the kernel (kinematics/frame_columns.h).
target_include_directories(frame_columns_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
# subject_scheduler_test checks a private unit of the run (run/subject_scheduler.h).
target_include_directories(subject_scheduler_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
# core_plan_test checks a private unit of the run's support (support/core_plan.h).
target_include_directories(core_plan_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
# The tests that write .mat files use matio directly as an independent writer;
# mat_reader_test holds the reader's in-memory path against its matio path
# (formats/mat_v5_reader.h).
target_link_libraries(mat_reader_test PRIVATE PkgConfig::MATIO)
target_include_directories(mat_reader_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
# mat_mapped_trial_test reads what the run began ahead (run/subject_pipeline.h).
target_include_directories(mat_mapped_trial_test PRIVATE ${PROJECT_SOURCE_DIR}/plugin/src)
target_link_libraries(mat_mapped_trial_test PRIVATE PkgConfig::MATIO jointkin_test_h5)
# checksum_test holds jointkin's XXH3 against libxxhash's own.
target_link_libraries(checksum_test PRIVATE PkgConfig::XXHASH)
# The fuzzer's v7.3 input that made HDF5 leak (tests/data/fuzz/SOURCE.md), read
# under valgrind when it is installed: any definite leak fails.
find_program(JOINTKIN_VALGRIND valgrind)
if(JOINTKIN_VALGRIND)
  add_test(NAME mat_reader_v73_leak
           COMMAND ${JOINTKIN_VALGRIND} --leak-check=full --errors-for-leak-kinds=definite
                   --error-exitcode=1 $<TARGET_FILE:mat_reader_test>
                   --gtest_filter=MatReaderV73.DamagedRootHeaderIsAnErrorWithoutALeak)
endif()
foreach(reader IN ITEMS result_file_test setup_test tracked_frame_test)  # they read results with the HDF5 API
  target_link_libraries(${reader} PRIVATE jointkin_test_h5)
endforeach()
target_link_libraries(registry_test PRIVATE tinyxml2::tinyxml2)

# Python checks: h5py reads our file; numpy reference agrees with the library.
if(JOINTKIN_PYTHON)
  add_test(NAME python_h5py_reference
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/check_against_numpy.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_h5py_reference)
endif()

# The Plug-in Gait comparison script on Vicon's static trial.
if(JOINTKIN_PYTHON)
  add_test(NAME python_compare_plugin_gait
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_compare_plugin_gait.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_compare_plugin_gait)
  # A setup's <Parameter> in place of the static trial's (the same trial and model).
  add_test(NAME python_setup_parameters
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_setup_parameters.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_setup_parameters)
endif()

# The analysis scripts (loaders, plot) against the HDF5 datasets.
if(JOINTKIN_PYTHON)
  add_test(NAME python_loaders
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_loaders.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_loaders)
endif()

# plot_angles.py: left and right in gait-lab colours, the normative band, and
# one name per trial in the example batch.
if(JOINTKIN_PYTHON)
  add_test(NAME python_plot_angles
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_plot_angles.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_plot_angles)
endif()

# Cluster-fit residuals and carried landmarks reach the file.
if(JOINTKIN_PYTHON)
  add_test(NAME python_fit_outputs
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_fit_outputs.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_fit_outputs)
endif()

# Batch runs: partial failure, --jobs, kill and resume, shards and merge.
if(JOINTKIN_PYTHON)
  add_test(NAME python_batch
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_batch.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_batch)
endif()

# scripts/slurm_batch.sh on a real one-node Slurm started by the test (root,
# slurm-wlm and munge; skipped with the reason where it cannot start).
add_test(NAME slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/run_slurm_test.sh
                 --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/slurm)
set_tests_properties(slurm PROPERTIES LABELS "slurm;cluster" SKIP_RETURN_CODE 77 TIMEOUT 120)

# Inputs kept, refused outputs, the lock, a full disk (tmpfs as root), resume keys.
if(JOINTKIN_PYTHON)
  add_test(NAME python_output_safety
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_output_safety.py
                   --cli $<TARGET_FILE:jointkin_cli> --source ${PROJECT_SOURCE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_output_safety)
endif()

# The floor plan: no include cycles and no upward ties between areas.
if(JOINTKIN_PYTHON)
  add_test(NAME layers
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_check_layers.py
                   --source ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/layers)
endif()

# The repository stands alone: no test, doc or script reads beside it.
if(JOINTKIN_PYTHON)
  add_test(NAME standalone
           COMMAND ${JOINTKIN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_check_standalone.py
                   --source ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/tmp/standalone)
endif()

# The Python package (plugin/python/): its API against the command line's
# files, its errors, its loader (pytest); and the example script's PNG.
if(JOINTKIN_BUILD_PYTHON)
  add_test(NAME python_package
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/python_package
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/package)
  add_test(NAME python_example
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/knee_angles.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/tmp/python_example/knee_flexion.png)
  set_tests_properties(python_package python_example PROPERTIES ENVIRONMENT
    "PYTHONPATH=${JOINTKIN_PYTHON_BUILD_DIR};JOINTKIN_SOURCE=${PROJECT_SOURCE_DIR};JOINTKIN_CLI=$<TARGET_FILE:jointkin_cli>")
endif()

if(JOINTKIN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# libFuzzer targets of the parsers (clang only); scripts/fuzz.sh builds and runs them.
option(JOINTKIN_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (needs clang++)" OFF)
if(JOINTKIN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
