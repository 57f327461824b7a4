configure_file(include/jointkin/version.h.in
               ${PROJECT_BINARY_DIR}/plugin/include/jointkin/version.h @ONLY)

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
add_library(jointkin SHARED
  src/error.cpp
  src/units.cpp
  src/marker_trial.cpp
  src/mat_reader.cpp
  src/mat_v5_check.cpp
  src/trc_reader.cpp
  src/c3d_reader.cpp
  src/csv_reader.cpp
  src/trial_checks.cpp
  src/signal.cpp
  src/trial_io.cpp
  src/rotation_sequence.cpp
  src/frames.cpp
  src/model.cpp
  src/registry.cpp
  src/document.cpp
  src/setup.cpp
  src/run.cpp
  src/extension.cpp
  src/model_xml.cpp
  src/least_squares_frame.cpp
  src/kinematics.cpp
  src/sha256.cpp
  src/bulk_math.cpp
  src/bulk_math_avx2.cpp
  src/hdf5_util.cpp
  src/result_file.cpp
)
add_library(jointkin::jointkin ALIAS jointkin)
# Only this file may use AVX2; it runs only after a run-time check.
set_source_files_properties(src/bulk_math_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
set_target_properties(jointkin PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(jointkin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/plugin/include>
  $<INSTALL_INTERFACE:include>)
# Public headers expose SimTK::Transform and Eigen matrices.
target_link_libraries(jointkin
  PUBLIC SimTKcommon Eigen3::Eigen
  PRIVATE tinyxml2::tinyxml2 PkgConfig::MATIO ${HDF5_C_LIBRARIES} mvec ${CMAKE_DL_LIBS} Threads::Threads ZLIB::ZLIB jointkin_warnings)
target_include_directories(jointkin SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(jointkin PRIVATE ${HDF5_C_DEFINITIONS})

add_executable(jointkin_cli
  cli/main.cpp
  cli/cmd_run.cpp
  cli/cmd_inspect.cpp
  cli/cmd_registry.cpp
  cli/cmd_merge.cpp
)
set_target_properties(jointkin_cli PROPERTIES OUTPUT_NAME jointkin)
target_link_libraries(jointkin_cli PRIVATE jointkin Threads::Threads jointkin_warnings)
