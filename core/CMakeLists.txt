# The method table (core/denoise/methods/) and the format table (core/io/formats/): one file per
# row, listed by generate_table, so a new method or format is one new file (and its test).
generate_table(METHOD_SOURCES DIR ${CMAKE_CURRENT_SOURCE_DIR}/denoise/methods TYPE MethodSpec SUFFIX method
  TEMPLATE denoise/method_list.cpp.in OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/method_list.cpp)
generate_table(FORMAT_SOURCES DIR ${CMAKE_CURRENT_SOURCE_DIR}/io/formats TYPE FormatSpec SUFFIX format
  WRAP MeshFormat TEMPLATE io/format_list.cpp.in OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/format_list.cpp)

# meshdenoise_mesh: the mesh model and util/, all that io may depend on. Eigen and OpenMP only.
add_library(meshdenoise_mesh STATIC
  mesh/tri_mesh.cpp
  mesh/adjacency.cpp
  mesh/weld.cpp
  mesh/shapes.cpp
  util/team_governor.cpp
)
target_include_directories(meshdenoise_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_mesh PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

# meshdenoise_core: the denoisers, their table and the metrics.
add_library(meshdenoise_core STATIC
  denoise/ntf_options.cpp
  denoise/tensor_field.cpp
  denoise/ntf.cpp
  denoise/face_ops.cpp
  denoise/smoothing_methods.cpp
  denoise/normal_methods.cpp
  denoise/adaptive.cpp
  denoise/adaptive_folds.cpp
  denoise/adaptive_regime.cpp
  denoise/adaptive_spikes.cpp
  denoise/adaptive_stop.cpp
  denoise/method_registry.cpp
  ${METHOD_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/method_list.cpp
  eval/metrics.cpp
  eval/feature_accuracy.cpp
  eval/surface_distance.cpp
)
target_link_libraries(meshdenoise_core PUBLIC meshdenoise_mesh)
# The denoisers' loops are the service's hot path: -O3 and no errno from sqrt (so it is one
# instruction, not a call guarded by a branch) took the 1M-triangle ntf run from 3.18 to 2.95 s
# (2 threads, alternating runs). Neither changes a result: no fast-math (outputs bit-identical,
# checked by hash). -ffp-contract=off keeps them so when built with FMA (-march=native, or
# CXXFLAGS): a fused a*b+c rounds once, and the output would depend on the build machine.
foreach(hot meshdenoise_mesh meshdenoise_core)
  target_compile_options(${hot} PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno -ffp-contract=off)
endforeach()

# meshdenoise_io: file formats. glTF through our own tinygltf build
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
  io/formats.cpp
  ${FORMAT_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/format_list.cpp
  io/raw_attribute.cpp
  io/mesh_io.cpp
  io/file_bytes.cpp
)
target_include_directories(meshdenoise_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(meshdenoise_io PRIVATE /usr/include/nlohmann)
target_compile_definitions(meshdenoise_io PRIVATE
  TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE TINYGLTF_NO_EXTERNAL_IMAGE TINYGLTF_NO_INCLUDE_STB_IMAGE
  TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE)
target_link_libraries(meshdenoise_io PUBLIC meshdenoise_mesh PRIVATE draco::draco nlohmann_json::nlohmann_json)
set_source_files_properties(io/gltf_tinygltf.cpp PROPERTIES COMPILE_OPTIONS "-w")

# meshdenoise_pipeline: read -> weld -> denoise -> write, the one function the CLI and the job
# worker call.
add_library(meshdenoise_pipeline STATIC
  pipeline/denoise_document.cpp
  pipeline/process.cpp
  pipeline/spatial_order.cpp
)
target_link_libraries(meshdenoise_pipeline PUBLIC meshdenoise_io meshdenoise_core)

# meshdenoise_render: pictures without a display (meshdenoise-render, the service's preview.png);
# PNG through Debian's libstb (stb_image_write's implementation).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
add_library(meshdenoise_render STATIC
  render/raster.cpp
  render/preview.cpp
)
target_link_libraries(meshdenoise_render PUBLIC meshdenoise_io PRIVATE PkgConfig::STB)
