# meshdenoise_core: mesh model, the denoisers and the metrics. Depends on Eigen (and OpenMP) only.
add_library(meshdenoise_core STATIC
  mesh/tri_mesh.cpp
  mesh/adjacency.cpp
  mesh/weld.cpp
  mesh/shapes.cpp
  denoise/ntf_options.cpp
  denoise/tensor_field.cpp
  denoise/ntf.cpp
  denoise/face_ops.cpp
  denoise/smoothing_methods.cpp
  denoise/normal_methods.cpp
  denoise/adaptive.cpp
  denoise/methods.cpp
  eval/metrics.cpp
  eval/surface_distance.cpp
)
target_include_directories(meshdenoise_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
# The denoisers' loops are the service's hot path: -O3 and no errno from sqrt (so it is one
# instruction, not a call guarded by a branch) took the 1M-triangle ntf run from 3.18 to 2.95 s
# (2 threads, alternating runs). Neither changes a result: no fast-math (outputs bit-identical,
# checked by hash). -ffp-contract=off keeps them so when built with FMA (-march=native, or
# CXXFLAGS): a fused a*b+c rounds once, and the output would depend on the build machine.
target_compile_options(meshdenoise_core PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno -ffp-contract=off)

# meshdenoise_io: file formats and the per-file pipeline. glTF through our own tinygltf build
# (no Draco inside tinygltf, no image decoding, no file system access: see ECOSYSTEM.md),
# Draco through Debian's libdraco (draco::Decoder is the part built for untrusted input).
add_library(meshdenoise_io STATIC
  io/off_obj.cpp
  io/ply.cpp
  io/gltf_tinygltf.cpp
  io/gltf_accessor.cpp
  io/gltf_reader.cpp
  io/gltf_writer.cpp
  io/gltf_prune.cpp
  io/draco_codec.cpp
  io/draco_header.cpp
  io/drc_io.cpp
  io/mesh_io.cpp
  io/file_bytes.cpp
  pipeline/denoise_document.cpp
)
target_include_directories(meshdenoise_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(meshdenoise_io PRIVATE /usr/include/nlohmann)
target_compile_definitions(meshdenoise_io PRIVATE
  TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE
  TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE)
target_link_libraries(meshdenoise_io PUBLIC meshdenoise_core PRIVATE draco::draco nlohmann_json::nlohmann_json)
set_source_files_properties(io/gltf_tinygltf.cpp PROPERTIES COMPILE_OPTIONS "-w")
