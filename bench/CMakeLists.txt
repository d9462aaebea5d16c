# Benchmarks print figures; they are not tests (no timing is asserted anywhere).
add_executable(quality quality.cpp)
target_link_libraries(quality PRIVATE meshdenoise_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(quality PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(quality PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(robustness robustness.cpp robustness_cases.cpp)
target_link_libraries(robustness PRIVATE meshdenoise_pipeline CLI11::CLI11)
target_compile_definitions(robustness PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(robustness PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(io io.cpp)
target_link_libraries(io PRIVATE meshdenoise_pipeline CLI11::CLI11)
target_compile_definitions(io PRIVATE MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(io PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(cancel cancel.cpp)
target_link_libraries(cancel PRIVATE meshdenoise_pipeline CLI11::CLI11)
target_compile_definitions(cancel PRIVATE MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(cancel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

find_package(benchmark REQUIRED)
add_executable(speed speed.cpp)
target_link_libraries(speed PRIVATE meshdenoise_pipeline benchmark::benchmark)
target_compile_definitions(speed PRIVATE MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# The bounded load test: starts its own server, checks every answer and result, prints figures.
if(TARGET meshdenoise-server)
  add_executable(load load.cpp ../tests/server_process.cpp ../tests/postgres_server.cpp ../tests/helpers.cpp)
  target_include_directories(load PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(load PRIVATE meshdenoise_pipeline PkgConfig::HTTPLIB CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(load PRIVATE MESHDENOISE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  add_dependencies(load meshdenoise-server)
  if(MESHDENOISE_BUILD_TESTS)
    add_test(NAME load COMMAND load)
    set_tests_properties(load PROPERTIES TIMEOUT 600)
  endif()
endif()
