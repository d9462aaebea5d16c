find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(meshdenoise_tests
  helpers.cpp
  test_mesh.cpp
  test_ntf.cpp
  test_io.cpp
  test_shared.cpp
)
target_link_libraries(meshdenoise_tests PRIVATE meshdenoise_io GTest::gtest_main)
# The I/O tests look inside the glTF/Draco documents: same tinygltf macros as meshdenoise_io.
target_include_directories(meshdenoise_tests PRIVATE /usr/include/nlohmann)
target_compile_definitions(meshdenoise_tests PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE
  TINYGLTF_NO_EXTERNAL_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE)
target_compile_definitions(meshdenoise_tests PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(meshdenoise_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${CMAKE_BINARY_DIR}/bin)
add_test(NAME validate_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(cli validate_outputs PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
