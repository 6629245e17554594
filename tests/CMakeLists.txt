find_package(GTest REQUIRED)
# GCC 12 at -O3 reports false stringop-overflow / restrict warnings inside libstdc++'s string
# construction (GCC bugs 105329, 105651) for the tests' string building; they are not ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-stringop-overflow -Wno-restrict)
endif()
# tests/scenes: generated scenes for the scale, leak and light-group tests (a library and the
# building's command).
add_library(building_generator STATIC scenes/building_generator.cpp scenes/classroom_circuits.cpp)
target_include_directories(building_generator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(building_generator PUBLIC glm::glm PRIVATE TinyGLTF::TinyGLTF)
target_compile_definitions(building_generator PRIVATE RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
add_executable(generate_building scenes/generate_building_main.cpp)
target_link_libraries(generate_building PRIVATE building_generator)
# Work-plane calculation points of a room (tests and tests/bench/experiments).
add_library(work_plane STATIC scenes/work_plane.cpp)
target_include_directories(work_plane PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(work_plane PUBLIC radiosity_engine)

file(GLOB_RECURSE UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/storage/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*_test.cpp)
add_executable(unit_tests ${UNIT_TESTS} test_paths.cpp)
target_link_libraries(unit_tests PRIVATE radiosity_engine radiosity_jobs building_generator work_plane SQLite::SQLite3 nlohmann_json::nlohmann_json OpenEXR::OpenEXR Imath::Imath TinyGLTF::TinyGLTF embree GTest::gtest_main)
target_compile_definitions(unit_tests PRIVATE
  RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  RADIOSITY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RADIOSITY_CLI="$<TARGET_FILE:radiosity>"
  RADIOSITY_GENERATE_BUILDING="$<TARGET_FILE:generate_building>")
add_dependencies(unit_tests radiosity generate_building)
include(GoogleTest)
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Under ThreadSanitizer (-DRADIOSITY_TSAN=ON): the solver's tests (tests/engine/solver), whose
# solves run on TBB's threads, in an executable of their own so that the TSan build compiles only
# the engine and these. .ci/run runs the ones that solve with two threads.
if(RADIOSITY_TSAN)
  file(GLOB SOLVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/solver/*_test.cpp)
  add_executable(solver_parallel_tests ${SOLVER_TESTS} test_paths.cpp)
  target_link_libraries(solver_parallel_tests PRIVATE radiosity_engine TinyGLTF::TinyGLTF embree GTest::gtest_main)
  target_compile_definitions(solver_parallel_tests PRIVATE
    RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    RADIOSITY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADIOSITY_CLI="")
endif()

# tests/stability: the numerical-stability suite: stiff rooms, extreme scales,
# bad shapes and extreme values, each against a closed form. Its own executable and label, so CI
# can run it apart from the unit tests.
file(GLOB_RECURSE STABILITY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stability/*_test.cpp)
add_executable(stability_tests ${STABILITY_TESTS} test_paths.cpp)
target_link_libraries(stability_tests PRIVATE radiosity_engine radiosity_jobs SQLite::SQLite3 nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF embree GTest::gtest_main)
target_compile_definitions(stability_tests PRIVATE
  RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  RADIOSITY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
gtest_discover_tests(stability_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS stability)

file(GLOB_RECURSE INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*_test.cpp)
if(INTEGRATION_TESTS)
  add_executable(integration_tests ${INTEGRATION_TESTS} test_paths.cpp)
  pkg_check_modules(TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  target_link_libraries(integration_tests PRIVATE radiosity_engine radiosity_jobs work_plane building_generator nlohmann_json::nlohmann_json PkgConfig::TEST_HTTPLIB GTest::gtest_main)
  target_compile_definitions(integration_tests PRIVATE
    RADIOSITY_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    RADIOSITY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADIOSITY_CLI="$<TARGET_FILE:radiosity>")
  add_dependencies(integration_tests radiosity)
  gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
endif()

if(RADIOSITY_BENCHMARKS)
  add_subdirectory(bench)
endif()

# A real single-node Slurm cluster on this machine (skipped, exit 77, where it cannot run).
# It mostly waits on the scheduler (43 s, about 8 s of CPU), so it runs beside the others, and
# its COST starts it first: run serially at the end, it added its whole time to the suite's.
add_test(NAME slurm_executor
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_executor_test.sh $<TARGET_FILE:radiosity>
          ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/data)
set_tests_properties(slurm_executor PROPERTIES LABELS integration SKIP_RETURN_CODE 77 COST 1000 TIMEOUT 300)

# deploy/: the systemd units, the Kubernetes manifests, the container image (each skipped,
# exit 77 with the reason, where this machine lacks what it needs).
add_test(NAME systemd_units
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/systemd_units_test.sh $<TARGET_FILE:radiosity> ${PROJECT_SOURCE_DIR})
add_test(NAME kubernetes_manifests
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/kubernetes_manifests_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME container_image
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/container_image_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# deploy/nginx in front of a real server (about 3 s).
add_test(NAME nginx_proxy
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/nginx_proxy_test.sh $<TARGET_FILE:radiosity> ${PROJECT_SOURCE_DIR})
set_tests_properties(systemd_units kubernetes_manifests nginx_proxy PROPERTIES LABELS deploy SKIP_RETURN_CODE 77 TIMEOUT 300)
set_tests_properties(container_image PROPERTIES LABELS "deploy;container" SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 1800)

# tests/nightly: the regression's comparison logic, and its whole script once on a small
# building (a slowed and a wrong build must fail). The --quick run itself is a CI step.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME nightly_regression
  COMMAND ${Python3_EXECUTABLE} -m unittest -v test_nightly
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/nightly)
set_tests_properties(nightly_regression PROPERTIES LABELS nightly TIMEOUT 600
  ENVIRONMENT "RADIOSITY_BUILD=${CMAKE_BINARY_DIR}")

# tests/tools: the three.js recipe of docs/outputs.md on a real bake (GLTFLoader and EXRLoader in
# node, from tests/tools/node_modules; skipped, exit 77, without them).
add_test(NAME three_lightmap
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/three_lightmap_test.sh $<TARGET_FILE:radiosity>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(three_lightmap PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# tests/docs: the documentation against the program: every option of every subcommand's --help in
# docs/cli.md, every job-spec key the sources accept in docs/job-spec.md, the README's length
# and every relative link of README.md and docs/.
add_test(NAME docs
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/docs/docs_test.py $<TARGET_FILE:radiosity> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs PROPERTIES LABELS docs TIMEOUT 120)

# tests/lightmap_reference: lightmap texels and the point query against Radiance (pyradiance from
# PyPI, in a venv under the build folder; skipped, exit 77, where it cannot be installed). The
# converter's own checks (closed forms, the classroom's mgf2rad reference) take about 40 s and
# always run; the comparisons of both scenes' default bakes took 3.8 and 16.8 minutes on 2 busy
# cores (CPU 71 s and 393 s), so they run only with -DRADIOSITY_REFERENCE_TESTS=ON
# (ctest -L reference). Today's lightmaps fail their bounds (docs/validation.md).
set(lightmap_reference_venv ${CMAKE_BINARY_DIR}/lightmap-reference-venv)
add_test(NAME lightmap_reference_converter
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/run.sh ${lightmap_reference_venv}
          ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/test_converter.py)
set_tests_properties(lightmap_reference_converter PROPERTIES LABELS reference SKIP_RETURN_CODE 77 TIMEOUT 600
  RESOURCE_LOCK lightmap_reference_venv)
option(RADIOSITY_REFERENCE_TESTS "compare lightmap texels and the classroom's work plane with Radiance (slow)" OFF)
if(RADIOSITY_REFERENCE_TESTS)
  foreach(scene cornell_box.gltf classroom.glb)
    string(REGEX REPLACE "\\..*" "" name ${scene})
    add_test(NAME lightmap_reference_${name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/run.sh ${lightmap_reference_venv}
              ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/compare.py --radiosity $<TARGET_FILE:radiosity>
              --scene ${PROJECT_SOURCE_DIR}/tests/data/scenes/${scene}
              --work ${CMAKE_CURRENT_BINARY_DIR}/lightmap_reference/${name} -n 300
              --max-median 0.02 --max-p90 0.06 --max-worst 0.25 --max-vs-query 0.01)
    set_tests_properties(lightmap_reference_${name} PROPERTIES LABELS reference SKIP_RETURN_CODE 77 TIMEOUT 3600
      RESOURCE_LOCK lightmap_reference_venv RUN_SERIAL TRUE)
  endforeach()
  # The classroom's automatic work plane (EN 12464-1's mean and U0) against Radiance at its points.
  add_test(NAME grid_reference_classroom
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/run.sh ${lightmap_reference_venv}
            ${CMAKE_CURRENT_SOURCE_DIR}/lightmap_reference/grid_reference.py --radiosity $<TARGET_FILE:radiosity>
            --scene ${PROJECT_SOURCE_DIR}/tests/data/scenes/classroom.glb
            --work ${CMAKE_CURRENT_BINARY_DIR}/grid_reference/classroom --max-mean 0.02 --max-u0 0.03)
  set_tests_properties(grid_reference_classroom PROPERTIES LABELS reference SKIP_RETURN_CODE 77 TIMEOUT 3600
    RESOURCE_LOCK lightmap_reference_venv RUN_SERIAL TRUE)
endif()
# tests/browser: the viewer (viewer/) in Debian's headless chromium, driven by puppeteer-core
# (tests/tools), against the Cornell box's and the classroom's bakes and a job server's page.
find_program(NODE_PROGRAM node REQUIRED)
# report.html in the same chromium: a bake's, and one with a constructed `lighting` rendered by
# tools/render_report.cpp (tests/data/report/lighting.json, hostile names included).
add_executable(render_report tools/render_report.cpp)
target_link_libraries(render_report PRIVATE radiosity_engine nlohmann_json::nlohmann_json)
add_test(NAME browser_report
  COMMAND ${NODE_PROGRAM} ${PROJECT_SOURCE_DIR}/tests/browser/report_test.mjs $<TARGET_FILE:radiosity>
          $<TARGET_FILE:render_report> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
set_tests_properties(browser_report PROPERTIES LABELS browser TIMEOUT 600)
# The job console (viewer/console.*) against a job server with a token: sign in, submit, follow,
# artifacts, report, cancel, purge.
add_test(NAME browser_console
  COMMAND ${NODE_PROGRAM} ${PROJECT_SOURCE_DIR}/tests/browser/console_test.mjs $<TARGET_FILE:radiosity>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser_console)
set_tests_properties(browser_console PROPERTIES LABELS browser TIMEOUT 600)
add_test(NAME browser_viewer
  COMMAND ${NODE_PROGRAM} ${PROJECT_SOURCE_DIR}/tests/browser/viewer_test.mjs $<TARGET_FILE:radiosity>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/browser_viewer)
set_tests_properties(browser_viewer PROPERTIES LABELS browser TIMEOUT 900)
