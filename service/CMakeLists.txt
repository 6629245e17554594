add_executable(radiosity radiosity_main.cpp cli.cpp cli_args.cpp photometry_report.cpp)
target_link_libraries(radiosity PRIVATE radiosity_jobs radiosity_engine nlohmann_json::nlohmann_json)
target_compile_definitions(radiosity PRIVATE RADIOSITY_VERSION="${PROJECT_VERSION}")
install(TARGETS radiosity)
