pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The command line without the HTTP commands: what every bake loads.
add_library(radiosity_cli STATIC cli.cpp cli_args.cpp photometry_report.cpp)
target_include_directories(radiosity_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(radiosity_cli PUBLIC radiosity_jobs radiosity_engine nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(radiosity_cli PRIVATE RADIOSITY_VERSION="${PROJECT_VERSION}")
# The server and its client, on cpp-httplib (and so OpenSSL): about 3.5 MiB of resident memory
# in any process that loads them, so only radiosity-http does (service/commands.h).
add_library(radiosity_http STATIC http_service.cpp serve_command.cpp client_command.cpp
  http_viewer.cpp viewer_files.cpp view_command.cpp content_types.cpp http_report.cpp
  http_routes.cpp upload_receiver.cpp guarded_server.cpp connection_stream.cpp connection_limiter.cpp connection_threads.cpp retention.cpp clients.cpp)
find_package(OpenSSL REQUIRED)
target_link_libraries(radiosity_http PUBLIC radiosity_cli PkgConfig::HTTPLIB OpenSSL::Crypto)

add_executable(radiosity radiosity_main.cpp http_exec.cpp)
target_link_libraries(radiosity PRIVATE radiosity_cli)
add_executable(radiosity-http radiosity_main.cpp http_in_process.cpp)
target_link_libraries(radiosity-http PRIVATE radiosity_http)
install(TARGETS radiosity radiosity-http)
add_dependencies(radiosity radiosity-http)
# radiosity view and GET /v1/jobs/{id}/view serve these files (viewer/CMakeLists.txt).
add_dependencies(radiosity-http radiosity_viewer)
