file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ENGINE_SOURCES EXCLUDE REGEX "/visibility/openvdb/")
add_library(radiosity_engine STATIC ${ENGINE_SOURCES})
target_include_directories(radiosity_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_engine
  PUBLIC radiosity_storage glm::glm TBB::tbb
  PRIVATE embree TinyGLTF::TinyGLTF OpenEXR::OpenEXR Imath::Imath nlohmann_json::nlohmann_json PkgConfig::STB
          Threads::Threads ${CMAKE_DL_LIBS})

# OpenVDB in a module of its own, loaded (dlopen) only by the voxel and hybrid visibility: linked
# into the program, libopenvdb.so alone would cost every bake ~27 MiB of resident memory
# (engine/visibility/voxel_grid.h). It goes to lib/radiosity beside bin/ when installed, and to
# build/lib/radiosity here, where build/service and build/tests find it the same way.
set(RADIOSITY_MODULE_DIR ${PROJECT_BINARY_DIR}/lib/radiosity)
add_library(radiosity_openvdb MODULE visibility/openvdb/openvdb_voxel_grid.cpp)
target_include_directories(radiosity_openvdb PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_openvdb PRIVATE OpenVDB::openvdb glm::glm TBB::tbb)
# Default symbol visibility: hidden copies of OpenVDB's header-instantiated statics crash
# openvdb::initialize(); RTLD_LOCAL keeps the module's symbols out of everyone else's way.
set_target_properties(radiosity_openvdb PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RADIOSITY_MODULE_DIR})
if(NOT RADIOSITY_SANITIZE)
  # Every symbol resolved at link time: the module must not lean on the engine's.
  target_link_options(radiosity_openvdb PRIVATE -Wl,--no-undefined)
endif()
target_compile_definitions(radiosity_engine PRIVATE RADIOSITY_BUILD_MODULE_DIR="${RADIOSITY_MODULE_DIR}")
add_dependencies(radiosity_engine radiosity_openvdb)
install(TARGETS radiosity_openvdb LIBRARY DESTINATION lib/radiosity)
