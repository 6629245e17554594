# libFuzzer targets for the parsers that read untrusted input. Configured on their own with clang
# (scripts/fuzz.sh: -DRADIOSITY_FUZZ=ON), so only the parsers are compiled, instrumented.
# Libraries from Debian (tinygltf, nlohmann-json's headers aside) are not instrumented: their
# crashes are still caught, but coverage guidance stops at their boundary.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g -O1)
add_link_options(-fsanitize=fuzzer,address,undefined)

file(GLOB PHOTOMETRY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/photometry/*.cpp)
file(GLOB GLTF_IMPORT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/scene/gltf_*.cpp)
add_library(fuzz_parsers STATIC
  ${PROJECT_SOURCE_DIR}/jobs/job_spec.cpp
  ${PROJECT_SOURCE_DIR}/jobs/grid_spec.cpp
  ${PROJECT_SOURCE_DIR}/engine/lighting/grid_spacing.cpp
  ${PROJECT_SOURCE_DIR}/engine/lighting/user_grid_json.cpp
  ${PROJECT_SOURCE_DIR}/jobs/upload_check.cpp
  ${PROJECT_SOURCE_DIR}/jobs/json_guard.cpp
  ${PROJECT_SOURCE_DIR}/engine/components.cpp
  ${PROJECT_SOURCE_DIR}/engine/core/safe_path.cpp
  ${GLTF_IMPORT_SOURCES}
  ${PROJECT_SOURCE_DIR}/engine/scene/luminaire.cpp
  ${PROJECT_SOURCE_DIR}/engine/scene/scene.cpp
  ${PROJECT_SOURCE_DIR}/engine/spectral/spectrum_csv.cpp
  ${PROJECT_SOURCE_DIR}/engine/spectral/spectrum.cpp
  ${PHOTOMETRY_SOURCES})
target_include_directories(fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_parsers PUBLIC glm::glm nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF PkgConfig::STB)

# The HTTP targets (http_*_fuzz): the service's route table and upload receiver, driven through
# Debian's cpp-httplib (a shared library, so not instrumented either) without a socket.
pkg_check_modules(FUZZ_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(fuzz_http STATIC
  ${PROJECT_SOURCE_DIR}/jobs/job_id.cpp
  ${PROJECT_SOURCE_DIR}/service/http_routes.cpp
  ${PROJECT_SOURCE_DIR}/service/upload_receiver.cpp
  ${PROJECT_SOURCE_DIR}/service/connection_stream.cpp)
target_link_libraries(fuzz_http PUBLIC fuzz_parsers PkgConfig::FUZZ_HTTPLIB)

file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name MATCHES "^http_")
    target_link_libraries(${name} PRIVATE fuzz_http)
  else()
    target_link_libraries(${name} PRIVATE fuzz_parsers)
  endif()
endforeach()
