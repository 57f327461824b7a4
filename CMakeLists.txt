cmake_minimum_required(VERSION 3.18)
project(jointkin VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Motion-capture markers to anatomical joint angles")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(JOINTKIN_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(JOINTKIN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(JOINTKIN_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

find_package(Simbody REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# One place for the warning set; every target of the project links it.
add_library(jointkin_warnings INTERFACE)
target_compile_options(jointkin_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 misreads SimTK's strided diagonal fill in Rotation() and Mat33(x)
  # as out of bounds once inlined (a false positive inside Simbody's headers).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds>
  $<$<BOOL:${JOINTKIN_WERROR}>:-Werror>)

add_subdirectory(plugin)

if(JOINTKIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS jointkin jointkin_cli jointkin_warnings EXPORT jointkinTargets
        LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin
        INCLUDES DESTINATION include)
install(DIRECTORY plugin/include/jointkin DESTINATION include)
install(FILES ${PROJECT_BINARY_DIR}/plugin/include/jointkin/version.h DESTINATION include/jointkin)
install(EXPORT jointkinTargets NAMESPACE jointkin:: DESTINATION lib/cmake/jointkin)
configure_package_config_file(cmake/jointkinConfig.cmake.in
  ${PROJECT_BINARY_DIR}/jointkinConfig.cmake INSTALL_DESTINATION lib/cmake/jointkin)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/jointkinConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/jointkinConfig.cmake
              ${PROJECT_BINARY_DIR}/jointkinConfigVersion.cmake
        DESTINATION lib/cmake/jointkin)
