file(GLOB_RECURSE STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(radiosity_storage STATIC ${STORAGE_SOURCES})
target_include_directories(radiosity_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_storage PUBLIC SQLite::SQLite3)
