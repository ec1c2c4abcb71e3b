pursuit_add_tests(pursuit_bus_tests pursuit_bus)
if(TARGET pursuit_bus_tests)
  # The portable-math test reads the cores' sources (no libm call may come back into them).
  target_compile_definitions(pursuit_bus_tests PRIVATE PURSUIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
