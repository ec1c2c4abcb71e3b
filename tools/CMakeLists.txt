# tools: the executables, and the libraries they share (config parsing, process plumbing, results).

# The built-in profiles: examples/paper.toml compiled in (tools/profiles.hpp).
file(READ ${PROJECT_SOURCE_DIR}/examples/paper.toml PURSUIT_PAPER_PROFILE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/paper.toml)
configure_file(profiles.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/profiles.cpp @ONLY)

add_library(pursuit_config STATIC config.cpp suggest.cpp ${CMAKE_CURRENT_BINARY_DIR}/profiles.cpp)
target_include_directories(pursuit_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_config PUBLIC pursuit_world pursuit_agents pursuit_bus_dds_options
                      PRIVATE tomlplusplus::tomlplusplus)
pursuit_strict(pursuit_config)

# The fuzz build (PURSUIT_FUZZ) needs only the config library (tests/fuzz compiles sweep.cpp itself).
if(PURSUIT_FUZZ)
  return()
endif()

add_library(pursuit_app STATIC app.cpp launcher.cpp net_hosts.cpp security_init.cpp)
target_include_directories(pursuit_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_app PUBLIC pursuit_config pursuit_bus_dds spdlog::spdlog CLI11::CLI11)
pursuit_strict(pursuit_app)

add_executable(pursuit-escapee pursuit_escapee.cpp)
target_link_libraries(pursuit-escapee PRIVATE pursuit_app CLI11::CLI11)
pursuit_strict(pursuit-escapee)
pursuit_lto_program(pursuit-escapee)

file(GLOB PURSUIT_EXPERIMENT_EXTRAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sweep.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/bench.cpp ${CMAKE_CURRENT_SOURCE_DIR}/slurm.cpp)
# Recordings (recording.sqlite): Debian's libsqlite3.
find_package(SQLite3 REQUIRED)
add_library(pursuit_recording STATIC recording.cpp)
target_include_directories(pursuit_recording PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_recording PUBLIC pursuit_world SQLite::SQLite3)
pursuit_strict(pursuit_recording)

add_library(pursuit_run STATIC experiment.cpp plots.cpp results.cpp rounds_csv.cpp statistics.cpp ${PURSUIT_EXPERIMENT_EXTRAS})
target_include_directories(pursuit_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_run PUBLIC pursuit_app pursuit_recording nlohmann_json::nlohmann_json
                      PRIVATE tomlplusplus::tomlplusplus pursuit_web)
pursuit_strict(pursuit_run)

add_executable(pursuit-chaser pursuit_chaser.cpp)
target_link_libraries(pursuit-chaser PRIVATE pursuit_app CLI11::CLI11)
pursuit_strict(pursuit-chaser)
pursuit_lto_program(pursuit-chaser)

add_executable(pursuit-world pursuit_world.cpp)
target_link_libraries(pursuit-world PRIVATE pursuit_run CLI11::CLI11)
pursuit_strict(pursuit-world)
pursuit_lto_program(pursuit-world)

# The web view (pursuit view): its page files are embedded at build time, served with Debian's
# cpp-httplib (a compiled library: its pkg-config flags must match how it was built).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(PURSUIT_WEB_FILES ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/view.js
    ${CMAKE_CURRENT_SOURCE_DIR}/web/view.css)
set(PURSUIT_WEB_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(OUTPUT ${PURSUIT_WEB_ASSETS}
                   COMMAND ${CMAKE_COMMAND} -DOUT=${PURSUIT_WEB_ASSETS} "-DFILES=${PURSUIT_WEB_FILES}"
                           -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
                   DEPENDS ${PURSUIT_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
                   COMMENT "Embedding the web view's page files" VERBATIM)
add_library(pursuit_web STATIC state_source.cpp dds_state_source.cpp local_state_source.cpp replay_source.cpp
            render.cpp web_view.cpp ${PURSUIT_WEB_ASSETS})
target_include_directories(pursuit_web PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_web PUBLIC pursuit_app pursuit_recording PRIVATE nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB)
pursuit_strict(pursuit_web)

# pursuit: the user's entry point; its subcommands are one file each.
file(GLOB PURSUIT_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(pursuit pursuit_main.cpp ${PURSUIT_COMMAND_SOURCES})
target_link_libraries(pursuit PRIVATE pursuit_run pursuit_web CLI11::CLI11)
pursuit_strict(pursuit)
pursuit_lto_program(pursuit)
# `pursuit run` starts these from its own folder.
add_dependencies(pursuit pursuit-world pursuit-chaser pursuit-escapee)
