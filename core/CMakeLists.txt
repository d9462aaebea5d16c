# meshdenoise_core: mesh model, the denoisers and the metrics. Depends on Eigen (and OpenMP) only.
add_library(meshdenoise_core STATIC
  mesh/tri_mesh.cpp
  mesh/adjacency.cpp
  mesh/weld.cpp
  denoise/ntf_options.cpp
  denoise/tensor_field.cpp
  denoise/ntf.cpp
  eval/metrics.cpp
)
target_include_directories(meshdenoise_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

# meshdenoise_io: file formats. glTF through our own tinygltf build (no Draco inside tinygltf,
# no image decoding, no file system access), Draco through Debian's libdraco.
add_library(meshdenoise_io STATIC
  io/off_obj.cpp
  io/ply.cpp
)
target_include_directories(meshdenoise_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_io PUBLIC meshdenoise_core)
