# Microbenchmarks (Google Benchmark, Debian's libbenchmark-dev): one executable per bench_*.cpp.
# They are built with the same flags as the library, so they measure what users get; a
# benchmark built otherwise (e.g. -march=native) must say so in bench/RESULTS.md.
find_package(benchmark REQUIRED)
file(GLOB HRMPLAN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${HRMPLAN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hrmplan::hrmplan benchmark::benchmark hrmplan_warnings)
endforeach()
# The bundled scenes (python/hrmplan/data/scenes) for bench_planner; the test data (the 3-D
# example plan) for bench_motion.
foreach(src ${HRMPLAN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  target_compile_definitions(${name} PRIVATE HRMPLAN_SCENES_DIR="${PROJECT_SOURCE_DIR}/python/hrmplan/data/scenes"
                                             HRMPLAN_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
endforeach()
