# libpursuit_bus: plain message structs, the Bus interface, LocalBus, fault injection. No DDS.
add_library(pursuit_bus STATIC
  atomic_file.cpp
  messages.cpp
  counters.cpp
  faults.cpp
  local_bus.cpp
  receive_faults.cpp
  sample_checks.cpp)
target_include_directories(pursuit_bus PUBLIC ${PROJECT_SOURCE_DIR})
pursuit_strict(pursuit_bus)

# libpursuit_bus_dds: DdsBus over Fast DDS; the only library that sees generated IDL code.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds/CMakeLists.txt)
  add_subdirectory(dds)
endif()
