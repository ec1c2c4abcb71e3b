# The Fast DDS bus: conversion and fault tests in one process, round trips against a second real
# process (pursuit-dds-probe, which echoes what it receives).
add_executable(pursuit-dds-probe probe_main.cpp)
target_link_libraries(pursuit-dds-probe PRIVATE pursuit_bus_dds)
pursuit_strict(pursuit-dds-probe)
pursuit_no_lto(pursuit-dds-probe)

pursuit_add_tests(pursuit_dds_tests pursuit_bus_dds)
if(TARGET pursuit_dds_tests)
  add_dependencies(pursuit_dds_tests pursuit-dds-probe pursuit-dds-baseline)
  target_compile_definitions(pursuit_dds_tests PRIVATE
    PURSUIT_DDS_PROBE="$<TARGET_FILE:pursuit-dds-probe>"
    PURSUIT_DDS_BASELINE="$<TARGET_FILE:pursuit-dds-baseline>"
    PURSUIT_QOS_DIR="${PURSUIT_QOS_DIR}")
endif()
