file(GLOB_RECURSE JOBS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(radiosity_jobs STATIC ${JOBS_SOURCES})
target_include_directories(radiosity_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_jobs PUBLIC radiosity_engine nlohmann_json::nlohmann_json PRIVATE SQLite::SQLite3 Threads::Threads)
