# End-to-end: the pursuit executable itself, distributed against in-process.
pursuit_add_tests(pursuit_integration_tests pursuit_run)
if(TARGET pursuit_integration_tests)
  target_compile_definitions(pursuit_integration_tests PRIVATE PURSUIT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                           PURSUIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(pursuit_integration_tests pursuit pursuit-dds-probe pursuit-dds-baseline)
endif()
