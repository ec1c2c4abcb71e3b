# libpursuit_bus_dds: DdsBus over Fast DDS, the QoS profiles, and IDL <-> struct conversion.
# The only library that includes Fast DDS or generated IDL headers; it keeps them out of its
# public headers (DdsBus hides them behind a pimpl, convert.hpp is included by tests only).
# The [bus] and [security] options alone (plain structs, their checks, the security folder's
# layout): what the config parser needs, without Fast DDS, so in-process users do not link it.
add_library(pursuit_bus_dds_options STATIC
  dds_options.cpp
  security_options.cpp)
target_include_directories(pursuit_bus_dds_options PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_bus_dds_options PUBLIC pursuit_bus)
# Where the QoS XML lives when DdsOptions::qos_file is empty.
target_compile_definitions(pursuit_bus_dds_options PRIVATE PURSUIT_QOS_DIR="${PURSUIT_QOS_DIR}")
pursuit_strict(pursuit_bus_dds_options)

add_library(pursuit_bus_dds STATIC
  convert.cpp
  participant.cpp
  watch_map.cpp
  dds_bus.cpp)
target_include_directories(pursuit_bus_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_bus_dds PUBLIC pursuit_bus_dds_options pursuit_bus pursuit_idl
                      PRIVATE fastrtps fastcdr spdlog::spdlog)
pursuit_strict(pursuit_bus_dds)
# Linked as an object into each executable (a static archive would drop it: nothing refers to it).
target_sources(pursuit_bus_dds INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/asan_options.cpp)

# The bare Fast DDS baseline: the system's message pattern with no computation (pursuit bench).
if(PURSUIT_FUZZ)
  return()  # the fuzz build has no programs
endif()
add_executable(pursuit-dds-baseline baseline_main.cpp)
target_link_libraries(pursuit-dds-baseline PRIVATE pursuit_bus_dds pursuit_idl fastrtps fastcdr CLI11::CLI11
                      nlohmann_json::nlohmann_json)
pursuit_strict(pursuit-dds-baseline)
pursuit_no_lto(pursuit-dds-baseline)
