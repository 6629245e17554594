find_package(benchmark REQUIRED)
pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE radiosity_engine benchmark::benchmark PkgConfig::BENCH_HTTPLIB nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE RADIOSITY_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                                             RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
  add_dependencies(${name} radiosity)
endforeach()

# The seed's experiments (issue 3): not a Google Benchmark, a driver of `radiosity bake` runs.
add_executable(experiments experiments.cpp)
target_link_libraries(experiments PRIVATE work_plane radiosity_jobs nlohmann_json::nlohmann_json)
target_include_directories(experiments PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(experiments PRIVATE RADIOSITY_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                                               RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
add_dependencies(experiments radiosity)
