# libFuzzer harnesses (HRMPLAN_BUILD_FUZZERS=ON, Clang; see README.md here). Each harness is also
# a ctest: `fuzz_<name>_replay` runs it once over its seed corpus and the saved regression inputs;
# with HRMPLAN_FUZZ_SECONDS > 0, `fuzz_<name>_run` fuzzes for that long (label "fuzz").
set(HRMPLAN_FUZZ_SECONDS 0 CACHE STRING "Seconds of fuzzing per harness registered as ctest 'fuzz_<name>_run' (0 = none)")

set(FUZZ_DATA ${PROJECT_SOURCE_DIR}/tests/data)
set(FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# name -> seed directories (beyond regressions/<name>)
set(FUZZ_SEEDS_scene ${FUZZ_DATA})
set(FUZZ_SEEDS_plan ${FUZZ_DATA})
set(FUZZ_SEEDS_robot ${PROJECT_SOURCE_DIR}/python/hrmplan/data)
set(FUZZ_SEEDS_numeric "")
set(FUZZ_SEEDS_planner ${PROJECT_SOURCE_DIR}/python/hrmplan/data/scenes)
set(FUZZ_SEEDS_float "")

# The timed CI run fuzzes each harness for HRMPLAN_FUZZ_SECONDS (at least 60 s in .ci/test) with
# a fixed -seed; tests/fuzz/campaign.sh runs the long campaigns (README.md here).
foreach(name scene plan robot numeric planner float)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE hrmplan::hrmplan hrmplan_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)

  set(regress ${FUZZ_DIR}/regressions/${name})
  set(dict "")
  if(EXISTS ${FUZZ_DIR}/${name}.dict)
    set(dict -dict=${FUZZ_DIR}/${name}.dict)
  endif()
  set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}/)
  file(MAKE_DIRECTORY ${artifacts} ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  # Replay: every seed and regression input once (-runs=0 executes the corpus, then stops).
  add_test(NAME fuzz_${name}_replay
           COMMAND fuzz_${name} -runs=0 -artifact_prefix=${artifacts} ${regress} ${FUZZ_SEEDS_${name}})
  set_tests_properties(fuzz_${name}_replay PROPERTIES LABELS "fuzz-replay")
  if(HRMPLAN_FUZZ_SECONDS GREATER 0)
    # New inputs go to the first (scratch) corpus directory; the seeds are only read. -timeout=30:
    # on a slow, shared CI machine a slow input is not a hang (the campaigns use 10 s).
    add_test(NAME fuzz_${name}_run
             COMMAND fuzz_${name} -seed=1 -max_total_time=${HRMPLAN_FUZZ_SECONDS}
                     -timeout=30 -rss_limit_mb=2048
                     -max_len=8192 -print_final_stats=1 -artifact_prefix=${artifacts} ${dict}
                     ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name} ${regress} ${FUZZ_SEEDS_${name}})
    set_tests_properties(fuzz_${name}_run PROPERTIES LABELS "fuzz" TIMEOUT 600)
  endif()
endforeach()
