cmake_minimum_required(VERSION 3.25)
project(pursuit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PURSUIT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(PURSUIT_BUILD_TESTS "Build the GoogleTest suite" ON)
# The libFuzzer targets (tests/fuzz, clang only): builds just the libraries they need, no executables.
option(PURSUIT_FUZZ "Build the libFuzzer targets instead of the programs and GoogleTest suite" OFF)

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Deterministic floating point everywhere (same results in one process or five): no FMA contraction.
add_compile_options(-ffp-contract=off)
if(PURSUIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PURSUIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PURSUIT_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  # Coverage for libFuzzer everywhere; only the fuzz targets link its main (tests/fuzz).
  # UBSan does not recover, so undefined behaviour is a crash the fuzzer reports.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Release builds optimize the four programs across files at link time (x1.07 in-process, the same
# bits: LTO changes neither the operations nor their order, and contraction stays off). Objects are
# "fat", GIMPLE and machine code both, so the test executables and tools built with
# pursuit_no_lto() link the machine code as usual and only the programs pay for an LTO link.
option(PURSUIT_LTO "Link-time optimization of the release programs (GCC)" ON)
set(PURSUIT_LTO_ACTIVE OFF)
if(PURSUIT_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND NOT PURSUIT_SANITIZE AND NOT PURSUIT_FUZZ)
  set(PURSUIT_LTO_ACTIVE ON)
  add_compile_options(-flto=auto -ffat-lto-objects)
endif()
# A program: linked with LTO when it is on.
function(pursuit_lto_program target)
  if(PURSUIT_LTO_ACTIVE)
    target_link_options(${target} PRIVATE -flto=auto)
  endif()
endfunction()
# Not a program (tests, probes, baselines): linked as usual, from the fat objects' machine code.
# GCC would otherwise run LTO on every executable that links an object carrying GIMPLE.
function(pursuit_no_lto target)
  if(PURSUIT_LTO_ACTIVE)
    target_link_options(${target} PRIVATE -fno-lto)
  endif()
endfunction()

# Project code is held to warnings-as-errors; generated and third-party code is not.
function(pursuit_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

set(PURSUIT_QOS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/bus/qos)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(idl)
add_subdirectory(bus)
add_subdirectory(world)
add_subdirectory(agents)
add_subdirectory(tools)

if(PURSUIT_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
elseif(PURSUIT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
