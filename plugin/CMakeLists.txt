configure_file(include/jointkin/version.h.in
               ${PROJECT_BINARY_DIR}/plugin/include/jointkin/version.h @ONLY)

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(jointkin SHARED
  # support/: what every layer needs and that knows no biomechanics
  src/support/error.cpp
  src/support/units.cpp
  src/support/text.cpp
  src/support/checksum.cpp
  src/support/checksum_avx2.cpp
  src/support/file_io.cpp
  src/support/input_file.cpp
  src/support/output_lock.cpp
  src/support/bulk_math.cpp
  src/support/bulk_math_avx2.cpp
  src/support/bulk_math_avx512.cpp
  # trials/: MarkerTrial and what is done to one (mean, gaps, filter, summary, import steps)
  src/trials/marker_trial.cpp
  src/trials/time_column.cpp
  src/trials/marker_columns.cpp
  src/trials/signal.cpp
  src/trials/trial_summary.cpp
  src/trials/trial_import.cpp
  # formats/: files to MarkerTrial and back, one file per format, plus the table
  src/formats/trial_io.cpp
  src/formats/mat_reader.cpp
  src/formats/mat_mapped_trial.cpp
  src/formats/mat_v5_check.cpp
  src/formats/mat_v5_elements.cpp
  src/formats/mat_v73_reader.cpp
  src/formats/mat_variables.cpp
  src/formats/trc_reader.cpp
  src/formats/c3d_reader.cpp
  src/formats/c3d_writer.cpp
  src/formats/csv_reader.cpp
  src/formats/csv_writer.cpp
  # kinematics/: sequences, frames, rules, conventions, calibration, the kernel
  src/kinematics/rotation_sequence.cpp
  src/kinematics/frames.cpp
  src/kinematics/rules.cpp
  src/kinematics/three_marker_frame.cpp
  src/kinematics/cluster_fit_frame.cpp
  src/kinematics/cgm.cpp
  src/kinematics/cgm_frame.cpp
  src/kinematics/tracked_frame.cpp
  src/kinematics/sequence_convention.cpp
  src/kinematics/model.cpp
  src/kinematics/kinematics.cpp
  src/kinematics/frame_columns.cpp
  src/kinematics/frame_columns_avx2.cpp
  src/kinematics/kinematics_block.cpp
  src/kinematics/static_checks.cpp
  # documents/: XML to Model and Setup through the registry; extensions
  src/documents/registry.cpp
  src/documents/builtin_types.cpp
  src/documents/document.cpp
  src/documents/extension.cpp
  src/documents/model_types.cpp
  src/documents/cgm_types.cpp
  src/documents/three_marker_frame_type.cpp
  src/documents/tracked_frame_type.cpp
  src/documents/model_builder.cpp
  src/documents/model_xml.cpp
  src/documents/setup_types.cpp
  src/documents/subject_patterns.cpp
  src/documents/setup.cpp
  # results/: the HDF5 layout: write, read the index, merge
  src/results/hdf5_util.cpp
  src/results/partial_file.cpp
  src/results/result_layout.cpp
  src/results/result_file.cpp
  src/results/result_info.cpp
  src/results/result_merge.cpp
  # run/: scheduling subjects, resuming, one subject's pipeline
  src/run/run.cpp
  src/run/output_guard.cpp
  src/run/resume.cpp
  src/run/subject_pipeline.cpp
  src/run/subject_scheduler.cpp
)
add_library(jointkin::jointkin ALIAS jointkin)
# Only these files may use AVX2 or AVX-512; they run only after a run-time check.
set_source_files_properties(src/support/bulk_math_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
set_source_files_properties(src/support/checksum_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
set_source_files_properties(src/support/bulk_math_avx512.cpp PROPERTIES COMPILE_OPTIONS -mavx512f)
set_source_files_properties(src/kinematics/frame_columns_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
# The kernel's column loops vectorise only if sqrt need not set errno (values unchanged).
set_source_files_properties(src/kinematics/frame_columns.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
set_target_properties(jointkin PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Private headers are included by area: "support/bulk_math.h".
target_include_directories(jointkin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(jointkin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/plugin/include>
  $<INSTALL_INTERFACE:include>)
# Public headers expose SimTK::Transform and Eigen matrices.
target_link_libraries(jointkin
  PUBLIC SimTKcommon Eigen3::Eigen
  PRIVATE tinyxml2::tinyxml2 PkgConfig::MATIO ${HDF5_C_LIBRARIES} mvec ${CMAKE_DL_LIBS} Threads::Threads ZLIB::ZLIB
          OpenSSL::Crypto PkgConfig::XXHASH jointkin_warnings)
target_include_directories(jointkin SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(jointkin PRIVATE ${HDF5_C_DEFINITIONS})

find_package(CLI11 REQUIRED)  # header-only; the tool's argument parser
add_executable(jointkin_cli
  cli/main.cpp
  cli/args.cpp
  cli/cmd_run.cpp
  cli/run_report.cpp
  cli/cmd_inspect.cpp
  cli/cmd_registry.cpp
  cli/cmd_merge.cpp
)
set_target_properties(jointkin_cli PROPERTIES OUTPUT_NAME jointkin)
target_link_libraries(jointkin_cli PRIVATE jointkin CLI11::CLI11 Threads::Threads jointkin_warnings)
