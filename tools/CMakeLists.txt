add_executable(meshdenoise meshdenoise_cli.cpp)
target_link_libraries(meshdenoise PRIVATE meshdenoise_io CLI11::CLI11)
