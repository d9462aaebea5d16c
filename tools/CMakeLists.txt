add_executable(meshdenoise meshdenoise_cli.cpp)
target_link_libraries(meshdenoise PRIVATE meshdenoise_pipeline CLI11::CLI11)

find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # Debian's libstb: stb_image_write's implementation
add_executable(meshdenoise-render render.cpp)
target_link_libraries(meshdenoise-render PRIVATE meshdenoise_pipeline CLI11::CLI11 PkgConfig::STB)
