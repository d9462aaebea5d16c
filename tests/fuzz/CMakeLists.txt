# Fuzz targets. With MESHDENOISE_FUZZ (clang, see tests/fuzz/run.sh) each is a libFuzzer
# program; otherwise each is built with replay_main.cpp into a program that runs the kept inputs
# of tests/fuzz/corpus/<name>/ (crashes found and fixed, and a few seeds) as a normal test.
set(FUZZ_TARGETS glb gltf drc off ply obj request http)
foreach(name IN LISTS FUZZ_TARGETS)
  if(MESHDENOISE_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME fuzz_regressions_${name} COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_link_libraries(fuzz_${name} PRIVATE meshdenoise_pipeline)
endforeach()
target_link_libraries(fuzz_request PRIVATE meshdenoise_service)
target_link_libraries(fuzz_http PRIVATE meshdenoise_service)
