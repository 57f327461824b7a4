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

# The Python package (plugin/python/, docs/python.md): on when pybind11 and
# the interpreter with its headers are found; Debian's /usr/bin/python3 first.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET
               HINTS /usr/lib/python3/dist-packages/pybind11/share/cmake/pybind11)
endif()
set(jointkin_python_default OFF)
if(Python_FOUND AND pybind11_FOUND)
  set(jointkin_python_default ON)
endif()
option(JOINTKIN_BUILD_PYTHON "Build the Python package jointkin (needs pybind11)"
       ${jointkin_python_default})
if(JOINTKIN_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "JOINTKIN_BUILD_PYTHON needs pybind11-dev and python3-dev")
  endif()
  # The interpreter's site-packages for packages not installed by the system
  # (sysconfig's platlib; Debian's python3: /usr/local/lib/python3.X/dist-packages,
  # where Debian wants local installs, not dpkg's /usr/lib/python3/dist-packages).
  execute_process(COMMAND ${Python_EXECUTABLE} -c
                          "import sysconfig; print(sysconfig.get_path('platlib'))"
                  OUTPUT_VARIABLE jointkin_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(JOINTKIN_PYTHON_INSTALL_DIR "${jointkin_platlib}" CACHE PATH
      "Where cmake --install puts the package jointkin")
  set(JOINTKIN_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
  add_subdirectory(plugin/python)
endif()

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
