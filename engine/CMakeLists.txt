file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(radiosity_engine STATIC ${ENGINE_SOURCES})
target_include_directories(radiosity_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_engine
  PUBLIC radiosity_storage glm::glm TBB::tbb
  PRIVATE embree OpenVDB::openvdb TinyGLTF::TinyGLTF OpenEXR::OpenEXR Imath::Imath nlohmann_json::nlohmann_json PkgConfig::STB Threads::Threads)
