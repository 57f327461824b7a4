# The test extension library, three builds of one source (see the file).
foreach(variant IN ITEMS ok wrong_version throws)
  add_library(jointkin_test_extension_${variant} MODULE test_extension.cpp)
  target_link_libraries(jointkin_test_extension_${variant} PRIVATE jointkin jointkin_warnings)
endforeach()
target_compile_definitions(jointkin_test_extension_wrong_version PRIVATE
  JOINTKIN_EXTENSION_BUILT_AGAINST="0.0.0-other")
target_compile_definitions(jointkin_test_extension_throws PRIVATE JOINTKIN_TEST_EXTENSION_THROWS)
