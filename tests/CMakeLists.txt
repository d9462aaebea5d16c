find_package(GTest REQUIRED)
include(GoogleTest)

# A method's own tests are tests/methods/test_NAME*.cpp, listed like its core/denoise/methods/NAME.cpp.
file(GLOB METHOD_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/methods/*.cpp)
add_executable(meshdenoise_tests
  helpers.cpp
  test_mesh.cpp
  test_io.cpp
  test_metrics.cpp
  test_methods.cpp
  test_shared.cpp
  test_draco_limits.cpp
  test_render.cpp
  test_spatial_order.cpp
  test_team_governor.cpp
  ${METHOD_TESTS}
)
target_include_directories(meshdenoise_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_tests PRIVATE meshdenoise_pipeline meshdenoise_render PkgConfig::STB GTest::gtest_main)
# The I/O tests look inside the glTF/Draco documents: same tinygltf macros as meshdenoise_io.
target_include_directories(meshdenoise_tests PRIVATE /usr/include/nlohmann)
target_compile_definitions(meshdenoise_tests PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE
  TINYGLTF_NO_EXTERNAL_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE)
target_compile_definitions(meshdenoise_tests PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(meshdenoise_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${CMAKE_BINARY_DIR}/bin)
add_test(NAME validate_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(cli validate_outputs PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

if(TARGET meshdenoise-server)
  add_subdirectory(fuzz)
  add_executable(meshdenoise_server_tests helpers.cpp server_process.cpp postgres_server.cpp test_server.cpp
    test_server_listing.cpp test_server_preview.cpp test_api_description.cpp test_server_faults.cpp test_server_hostile.cpp test_proxy.cpp
    test_cluster.cpp test_process_settings.cpp)
  target_link_libraries(meshdenoise_server_tests PRIVATE meshdenoise_pipeline PkgConfig::HTTPLIB PkgConfig::STB
    GTest::gtest_main)
  target_include_directories(meshdenoise_server_tests PRIVATE /usr/include/nlohmann)
  target_compile_definitions(meshdenoise_server_tests PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    MESHDENOISE_BIN_DIR="${CMAKE_BINARY_DIR}/bin" TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE
    TINYGLTF_NO_EXTERNAL_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE)
  add_dependencies(meshdenoise_server_tests meshdenoise-server)
  add_executable(meshdenoise_service_tests helpers.cpp server_process.cpp postgres_server.cpp test_service.cpp)
  target_link_libraries(meshdenoise_service_tests PRIVATE meshdenoise_service PkgConfig::PQXX GTest::gtest_main)
  target_compile_definitions(meshdenoise_service_tests PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    MESHDENOISE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(meshdenoise_service_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
  # One process, tests in order: the API-schema test reads the responses the others saved.
  add_test(NAME server COMMAND meshdenoise_server_tests --gtest_filter=-Cluster.*)
  # The same API tests against the PostgreSQL store (a private server the tests start), but for
  # those about the disk store's own files and faults.
  add_test(NAME server_postgres COMMAND meshdenoise_server_tests
    --gtest_filter=ServerTest.*:ServerFaults.*:-ServerTest.SigtermDrainsAndExitsZero:ServerFaults.AFullDisk*:ServerFaults.AReadOnly*)
  set_tests_properties(server_postgres PROPERTIES ENVIRONMENT MESHDENOISE_TEST_BACKEND=postgres)
  # Replicas sharing one PostgreSQL: any replica serves any job; a killed replica, a database restart.
  add_test(NAME cluster COMMAND meshdenoise_server_tests --gtest_filter=Cluster.*)
  add_test(NAME server_curl COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server_curl_test.sh ${CMAKE_BINARY_DIR}/bin)
  # The page in Debian's chromium (puppeteer-core), against the real server.
  add_test(NAME page COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/browser/page_test.mjs ${CMAKE_BINARY_DIR}/bin
    ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-output)
  set_tests_properties(server server_postgres cluster server_curl page PROPERTIES TIMEOUT 600)
  # scripts/test.sh runs the suite two at a time: the longest start first (seconds in the
  # sanitizer pass), so that the short ones fill the other slot beside them.
  set_tests_properties(cluster PROPERTIES COST 200)
  set_tests_properties(server PROPERTIES COST 80)
  set_tests_properties(server_postgres PROPERTIES COST 50)
  set_tests_properties(page PROPERTIES COST 40)
endif()
if(TARGET meshdenoise-server AND NOT MESHDENOISE_SANITIZE)  # sanitizer runtimes are not image packages
  add_test(NAME docker_image COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker_test.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
  # Builds the image for real (about 6 minutes on a fresh machine, less with the engine's cache).
  set_tests_properties(docker_image PROPERTIES TIMEOUT 1500 SKIP_RETURN_CODE 77 COST 600)
endif()
