add_executable(meshdenoise meshdenoise_cli.cpp)
target_link_libraries(meshdenoise PRIVATE meshdenoise_pipeline CLI11::CLI11)

add_executable(meshdenoise-render render.cpp)
target_link_libraries(meshdenoise-render PRIVATE meshdenoise_pipeline meshdenoise_render CLI11::CLI11)
