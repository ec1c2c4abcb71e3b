# libFuzzer targets (PURSUIT_FUZZ, `cmake --preset fuzz`; docs/fuzzing.md). Each is registered as a
# ctest test that fuzzes for PURSUIT_FUZZ_SECONDS from its committed corpus (corpus/<target>/, read
# only) plus what earlier runs found (build tree). A crash, sanitizer report, leak, timeout or
# failed property makes libFuzzer exit non-zero, so the test fails and the input is saved as
# build/fuzz/tests/fuzz/artifacts/<target>-crash-* (or -timeout-, -oom-, -leak-).
set(PURSUIT_FUZZ_SECONDS 15 CACHE STRING "How long ctest fuzzes each target (seconds)")
# A slow input is a finding: the 16 KB config once hung a run instead of failing.
set(PURSUIT_FUZZ_INPUT_TIMEOUT 10 CACHE STRING "libFuzzer -timeout: seconds one input may take")

set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
file(MAKE_DIRECTORY ${artifacts})

# pursuit_fuzz_target(<name> <max_len> <sources...> LIBS <libs...>): fuzz_<name> and its test.
function(pursuit_fuzz_target name max_len)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "LIBS")
  add_executable(fuzz_${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  pursuit_strict(fuzz_${name})
  set(found ${CMAKE_CURRENT_BINARY_DIR}/found/${name})
  file(MAKE_DIRECTORY ${found})
  add_test(NAME Fuzz.${name}
           COMMAND fuzz_${name} -max_total_time=${PURSUIT_FUZZ_SECONDS}
                   -timeout=${PURSUIT_FUZZ_INPUT_TIMEOUT} -rss_limit_mb=2048 -max_len=${max_len}
                   -print_final_stats=1 -artifact_prefix=${artifacts}/${name}-
                   ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  math(EXPR limit "${PURSUIT_FUZZ_SECONDS} + 120")
  set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT ${limit} LABELS fuzz)
endfunction()

# One target for every wire type (the first byte picks it): 16 KB config text plus headers.
pursuit_fuzz_target(wire 17000 wire_fuzz.cpp LIBS pursuit_bus_dds)
# Configs up to twice the experiment sample's 16 KB, so the size check is crossed both ways.
pursuit_fuzz_target(config 33000 config_fuzz.cpp LIBS pursuit_config pursuit_bus_dds)
pursuit_fuzz_target(sweep 8192 sweep_fuzz.cpp ${PROJECT_SOURCE_DIR}/tools/sweep.cpp
                    ${PROJECT_SOURCE_DIR}/tools/rounds_csv.cpp ${PROJECT_SOURCE_DIR}/tools/statistics.cpp
                    LIBS pursuit_config tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
pursuit_fuzz_target(qtable 4096 qtable_fuzz.cpp LIBS pursuit_agents)
# Eight doubles: the portable elementary functions every run's results come from.
pursuit_fuzz_target(math 64 math_fuzz.cpp LIBS pursuit_bus)

# Writes the wire and Q-table seeds (see make_corpus.cpp); not a test.
add_executable(fuzz_make_corpus make_corpus.cpp)
target_link_libraries(fuzz_make_corpus PRIVATE pursuit_bus_dds pursuit_agents)
pursuit_strict(fuzz_make_corpus)
