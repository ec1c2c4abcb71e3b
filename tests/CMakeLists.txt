include(GoogleTest)

# Test code is compiled and linked without LTO (its GIMPLE would only slow the build).
if(PURSUIT_LTO_ACTIVE)
  add_compile_options(-fno-lto)
endif()

# Shared scenario builders and process helpers for tests.
file(GLOB PURSUIT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(pursuit_test_support STATIC ${PURSUIT_TEST_SUPPORT})
target_include_directories(pursuit_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pursuit_test_support PUBLIC pursuit_bus pursuit_app GTest::gtest)

# pursuit_add_tests(<name> <libs...>): one GoogleTest binary from the calling folder's *_test.cpp.
function(pursuit_add_tests name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} pursuit_test_support GTest::gtest_main)
  pursuit_strict(${name})
  pursuit_no_lto(${name})
  # Suites named Shm*Test make Fast DDS-like files in /dev/shm or sweep all of it
  # (`pursuit shm-clean`): they hold ctest's dev_shm lock, so none runs while another's are there.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-Shm*Test.*" PROPERTIES TIMEOUT 300)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "Shm*Test.*"
                       PROPERTIES TIMEOUT 300 RESOURCE_LOCK dev_shm)
endfunction()

foreach(dir bus dds world agents tools integration web)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
