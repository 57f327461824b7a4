# The Python package `jointkin`: the compiled module jointkin._core (core.cpp,
# public headers only, like the CLI) and the pure-Python parts (jointkin/).
# In the build tree the package is assembled in ${PROJECT_BINARY_DIR}/python,
# so PYTHONPATH=<build>/python imports it (the tests do); `cmake --install`
# puts it into JOINTKIN_PYTHON_INSTALL_DIR.
# NO_EXTRAS: no LTO, which would lengthen the link and not touch where the time
# goes (libjointkin).
pybind11_add_module(jointkin_python MODULE NO_EXTRAS core.cpp)
set_target_properties(jointkin_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${JOINTKIN_PYTHON_BUILD_DIR}/jointkin)
target_link_libraries(jointkin_python PRIVATE jointkin jointkin_warnings)

set(JOINTKIN_PYTHON_SOURCES
  jointkin/__init__.py
  jointkin/errors.py
  jointkin/api.py
  jointkin/results.py
  jointkin/progress.py
)
set(copied)
foreach(f IN LISTS JOINTKIN_PYTHON_SOURCES)
  add_custom_command(OUTPUT ${JOINTKIN_PYTHON_BUILD_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                             ${JOINTKIN_PYTHON_BUILD_DIR}/${f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND copied ${JOINTKIN_PYTHON_BUILD_DIR}/${f})
endforeach()
add_custom_target(jointkin_python_sources ALL DEPENDS ${copied})
add_dependencies(jointkin_python jointkin_python_sources)

# Installed: the module finds libjointkin in <prefix>/lib through its RPATH.
file(RELATIVE_PATH to_lib ${JOINTKIN_PYTHON_INSTALL_DIR}/jointkin ${CMAKE_INSTALL_PREFIX}/lib)
set_target_properties(jointkin_python PROPERTIES INSTALL_RPATH "$ORIGIN/${to_lib}")
install(TARGETS jointkin_python LIBRARY DESTINATION ${JOINTKIN_PYTHON_INSTALL_DIR}/jointkin)
install(FILES ${JOINTKIN_PYTHON_SOURCES} DESTINATION ${JOINTKIN_PYTHON_INSTALL_DIR}/jointkin)
