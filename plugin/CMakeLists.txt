configure_file(include/jointkin/version.h.in
               ${PROJECT_BINARY_DIR}/plugin/include/jointkin/version.h @ONLY)

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The library's code is compiled once (jointkin_code) and linked twice: into
# the plugin libjointkin.so, which the Python package, the tests and
# extensions link, and into the jointkin tool (below).
add_library(jointkin_code OBJECT
  # support/: what every layer needs and that knows no biomechanics
  src/support/error.cpp
  src/support/units.cpp
  src/support/text.cpp
  src/support/checksum.cpp
  src/support/checksum_avx2.cpp
  src/support/file_io.cpp
  src/support/input_file.cpp
  src/support/output_lock.cpp
  src/support/array_memory.cpp
  src/support/core_plan.cpp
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
  src/kinematics/rotation_from_angles.cpp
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
# Only these files may use AVX2 or AVX-512; they run only after a run-time check.
set_source_files_properties(src/support/bulk_math_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
set_source_files_properties(src/support/checksum_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
set_source_files_properties(src/support/bulk_math_avx512.cpp PROPERTIES COMPILE_OPTIONS -mavx512f)
set_source_files_properties(src/kinematics/frame_columns_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
# The kernel's column loops vectorise only if sqrt need not set errno (values unchanged).
set_source_files_properties(src/kinematics/frame_columns.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# Private headers are included by area: "support/bulk_math.h".
target_include_directories(jointkin_code PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(jointkin_code PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/plugin/include>)
target_include_directories(jointkin_code SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(jointkin_code PRIVATE ${HDF5_C_DEFINITIONS})
# For the compile only: the headers and definitions of what the code uses.
target_link_libraries(jointkin_code
  PUBLIC SimTKcommon Eigen3::Eigen
  PRIVATE tinyxml2::tinyxml2 PkgConfig::MATIO OpenSSL::Crypto PkgConfig::XXHASH jointkin_warnings)

add_library(jointkin SHARED $<TARGET_OBJECTS:jointkin_code>)
add_library(jointkin::jointkin ALIAS jointkin)
set_target_properties(jointkin PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(jointkin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/plugin/include>
  $<INSTALL_INTERFACE:include>)
set(jointkin_private_libraries
  tinyxml2::tinyxml2 mvec ${CMAKE_DL_LIBS} Threads::Threads ZLIB::ZLIB PkgConfig::XXHASH)
# Public headers expose SimTK::Transform and Eigen matrices.
target_link_libraries(jointkin
  PUBLIC SimTKcommon Eigen3::Eigen
  PRIVATE ${jointkin_private_libraries} PkgConfig::MATIO ${HDF5_C_LIBRARIES} OpenSSL::Crypto)

# The tool links HDF5, matio and libcrypto statically where Debian ships
# their archives (libhdf5-dev, libmatio-dev, libssl-dev do). The shared
# libhdf5 needs libcurl, and with it 30 more libraries: `jointkin --version`
# took 20.8 ms with the 49 libraries of a dynamic tool and takes 8.6 ms linked
# this way (hyperfine); a 100-subject batch ran 9% faster and the 1 M-frame
# trial 8.6% (docs/data-path.md, "Seventh pass"). The archives are built for
# executables (-fPIE), not -fPIC, so the plugin cannot take them.
option(JOINTKIN_STATIC_TOOL "Link HDF5, matio and libcrypto into the jointkin tool statically" ON)
set(jointkin_tool_libraries jointkin)
set(jointkin_tool_is_static OFF)
if(JOINTKIN_STATIC_TOOL)
  # Each archive next to the shared library the code was compiled against.
  set(jointkin_hdf5_dir)
  foreach(library IN LISTS HDF5_C_LIBRARIES)
    if(library MATCHES "/libhdf5(_serial)?\\.so$")
      get_filename_component(jointkin_hdf5_dir ${library} DIRECTORY)
    endif()
  endforeach()
  get_filename_component(jointkin_crypto_dir "${OPENSSL_CRYPTO_LIBRARY}" DIRECTORY)
  find_library(JOINTKIN_HDF5_ARCHIVE NAMES libhdf5.a libhdf5_serial.a
               PATHS ${jointkin_hdf5_dir} NO_DEFAULT_PATH)
  find_library(JOINTKIN_MATIO_ARCHIVE NAMES libmatio.a PATHS ${MATIO_LIBRARY_DIRS}
               /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
               NO_DEFAULT_PATH)
  find_library(JOINTKIN_CRYPTO_ARCHIVE NAMES libcrypto.a PATHS ${jointkin_crypto_dir}
               NO_DEFAULT_PATH)
  find_library(JOINTKIN_SZ_LIBRARY NAMES sz)
  if(JOINTKIN_HDF5_ARCHIVE AND JOINTKIN_MATIO_ARCHIVE AND JOINTKIN_CRYPTO_ARCHIVE AND JOINTKIN_SZ_LIBRARY)
    # The library's objects from an archive: the tool takes only those it
    # calls. With --as-needed, libSimTKcommon.so (and LAPACK, BLAS, gfortran
    # behind it) is loaded only if one of them calls into it; the run uses
    # Simbody's inline Rotation and Transform code only (4 ms of each start).
    add_library(jointkin_tool_code STATIC $<TARGET_OBJECTS:jointkin_code>)
    set(jointkin_tool_is_static ON)
    # zlib, szip (with libaec behind it) and xxhash from their archives too
    # where Debian ships them (zlib1g-dev, libaec-dev, libxxhash-dev do): 4
    # libraries fewer to load, 1-1.7 ms of each run (docs/data-path.md,
    # "Eighth pass"). tinyxml2 and the C++ runtime stay shared: Debian has
    # no libtinyxml2.a, and it brings libstdc++.so with it.
    set(jointkin_small_archives)
    foreach(name IN ITEMS sz aec z xxhash)
      find_library(JOINTKIN_${name}_ARCHIVE NAMES lib${name}.a
                   PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} NO_DEFAULT_PATH)
      list(APPEND jointkin_small_archives ${JOINTKIN_${name}_ARCHIVE})
    endforeach()
    set(jointkin_tool_private ${jointkin_private_libraries})
    if(JOINTKIN_sz_ARCHIVE AND JOINTKIN_aec_ARCHIVE AND JOINTKIN_z_ARCHIVE AND JOINTKIN_xxhash_ARCHIVE)
      list(REMOVE_ITEM jointkin_tool_private ZLIB::ZLIB PkgConfig::XXHASH)
    else()
      set(jointkin_small_archives ${JOINTKIN_SZ_LIBRARY})
    endif()
    set(jointkin_tool_libraries jointkin_tool_code -Wl,--as-needed SimTKcommon Eigen3::Eigen
        ${jointkin_tool_private} ${JOINTKIN_MATIO_ARCHIVE} ${JOINTKIN_HDF5_ARCHIVE}
        ${jointkin_small_archives} m ${JOINTKIN_CRYPTO_ARCHIVE})
  else()
    message(STATUS "jointkin tool: linked to libjointkin.so (no static libhdf5.a, "
                   "libmatio.a or libcrypto.a beside the shared ones, or no libsz)")
  endif()
endif()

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
target_include_directories(jointkin_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                ${PROJECT_BINARY_DIR}/plugin/include)
target_link_libraries(jointkin_cli PRIVATE ${jointkin_tool_libraries} CLI11::CLI11 Threads::Threads
                                           jointkin_warnings)
if(jointkin_tool_is_static)
  # An extension (jointkin -L) links libjointkin.so: its calls into jointkin
  # must reach the tool's own copy, which holds the registry. The tool
  # exports the library's symbols, and those come first in the lookup.
  target_link_options(jointkin_cli PRIVATE
    -Wl,--dynamic-list=${CMAKE_CURRENT_SOURCE_DIR}/cli/exported_symbols.list)
  set_property(TARGET jointkin_cli APPEND PROPERTY LINK_DEPENDS
               ${CMAKE_CURRENT_SOURCE_DIR}/cli/exported_symbols.list)
endif()
