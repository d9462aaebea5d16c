find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # Debian ships no CMake config
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET GLOBAL libpqxx)  # the cluster's PostgreSQL job store

# The route table (server/routes/): one file per endpoint, listed by generate_table.
generate_table(ROUTE_SOURCES DIR ${CMAKE_CURRENT_SOURCE_DIR}/routes TYPE RouteSpec SUFFIX route
  TEMPLATE route_list.cpp.in OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/route_list.cpp)

# The browser page (ui/) and the three.js files it imports (npm `three`, pinned in
# package-lock.json, installed by scripts/setup.sh), embedded in the server; names under /ui/.
set(THREE ${CMAKE_SOURCE_DIR}/node_modules/three)
file(GLOB UI_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/ui/*)
list(SORT UI_FILES)
set(UI_ASSETS "")
foreach(f ${UI_FILES})
  get_filename_component(name ${f} NAME)
  list(APPEND UI_ASSETS ${name} ${f})
endforeach()
foreach(f build/three.module.js build/three.core.js LICENSE)
  list(APPEND UI_ASSETS three/${f} ${THREE}/${f})
endforeach()
foreach(f loaders/GLTFLoader.js loaders/DRACOLoader.js loaders/PLYLoader.js loaders/OBJLoader.js
    controls/OrbitControls.js utils/BufferGeometryUtils.js utils/SkeletonUtils.js
    libs/draco/draco_decoder.wasm libs/draco/draco_wasm_wrapper.js)
  list(APPEND UI_ASSETS three/addons/${f} ${THREE}/examples/jsm/${f})
endforeach()
embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/ui_assets.cpp TEMPLATE ui_assets.cpp.in FILES ${UI_ASSETS})

add_library(meshdenoise_service STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/ui_assets.cpp
  ${ROUTE_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/route_list.cpp
  problem.cpp
  job_params.cpp
  job_record.cpp
  table_json.cpp
  disk_job_store.cpp
  job_events.cpp
  job_runner.cpp
  preview_renderer.cpp
  backend.cpp
  pg/pg_pool.cpp
  pg/pg_job_events.cpp
  pg/pg_job_store.cpp
  metrics.cpp
  api.cpp
  config.cpp
  http_framing.cpp
  connection_front.cpp
  log.cpp
)
target_include_directories(meshdenoise_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshdenoise_service PUBLIC meshdenoise_pipeline meshdenoise_render nlohmann_json::nlohmann_json spdlog::spdlog CLI11::CLI11
  PRIVATE PkgConfig::PQXX)

add_executable(meshdenoise-server main.cpp http_server.cpp)
target_link_libraries(meshdenoise-server PRIVATE meshdenoise_service PkgConfig::HTTPLIB)
