find_package(benchmark REQUIRED)
pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE radiosity_engine benchmark::benchmark PkgConfig::BENCH_HTTPLIB nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                             RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
  add_dependencies(${name} radiosity)
endforeach()

# The seed's experiments and error against run time: not Google Benchmarks,
# drivers of `radiosity bake` runs.
add_library(bake_runner STATIC bake_runner.cpp)
target_include_directories(bake_runner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bake_runner PUBLIC radiosity_engine radiosity_jobs nlohmann_json::nlohmann_json)
target_compile_definitions(bake_runner PRIVATE RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
foreach(driver experiments error_vs_time)
  add_executable(${driver} ${driver}.cpp)
  target_link_libraries(${driver} PRIVATE bake_runner work_plane)
  target_compile_definitions(${driver} PRIVATE RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  add_dependencies(${driver} radiosity)
endforeach()
# The light groups' cost is measured on the classroom's circuits and the generated building.
target_link_libraries(light_groups_bench PRIVATE building_generator)
