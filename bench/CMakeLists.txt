# Benchmarks print figures; they are not tests (no timing is asserted anywhere).
add_executable(quality quality.cpp)
target_link_libraries(quality PRIVATE meshdenoise_io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(quality PRIVATE MESHDENOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(quality PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

find_package(benchmark REQUIRED)
add_executable(speed speed.cpp)
target_link_libraries(speed PRIVATE meshdenoise_core benchmark::benchmark)
target_compile_definitions(speed PRIVATE MESHDENOISE_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
