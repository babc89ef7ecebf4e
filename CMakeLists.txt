cmake_minimum_required(VERSION 3.16)
project(hrmplan VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Collision-free motion planning for hyper-redundant manipulators with dynamic safety envelopes")

# Tests default on only when hrmplan is the top-level project (not when vendored).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(HRMPLAN_TOP_LEVEL ON)
else()
  set(HRMPLAN_TOP_LEVEL OFF)
endif()

option(HRMPLAN_BUILD_TESTS "Build the C++ test suite (Catch2 v2)" ${HRMPLAN_TOP_LEVEL})
option(HRMPLAN_BUILD_BENCHMARKS "Build the microbenchmarks (Google Benchmark)" OFF)
option(HRMPLAN_BUILD_PYTHON "Build the pybind11 module hrmplan._core" OFF)
set(HRMPLAN_SANITIZE "" CACHE STRING "Sanitizers for every target of this build, e.g. address,undefined")
option(HRMPLAN_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (Clang only; a whole-build setting)" OFF)

if(HRMPLAN_SANITIZE)
  # A whole-build setting (not a property of the exported target): every object must agree.
  add_compile_options(-fsanitize=${HRMPLAN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HRMPLAN_SANITIZE})
endif()

if(HRMPLAN_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HRMPLAN_BUILD_FUZZERS needs Clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage feedback for the library (below) and the harnesses (-fsanitize=fuzzer, which also links
  # libFuzzer's main: tests/fuzz/CMakeLists.txt). The Catch2 suite's own objects get none: nothing
  # fuzzes them, and the instrumentation only costs compile time; the suite still builds here.
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Debian's FCL 0.7 config exports a plain `fcl` target and find_dependency()s ccd and octomap.
find_package(fcl 0.6 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# Warnings for our own targets only; never exported.
add_library(hrmplan_warnings INTERFACE)
target_compile_options(hrmplan_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)

# The compiled part: explicit double instantiations and everything touching FCL, JSON or files.
# src/ mirrors include/hrmplan/'s areas (kinematics, envelope, collision, geometry, planning, io,
# core); each area's private headers are in its detail/.
file(GLOB_RECURSE HRMPLAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrmplan STATIC ${HRMPLAN_SOURCES})
# The SIMD kinematics kernels must not fuse a*b+c (FMA) so that every instruction set, and a
# batch versus a loop of single calls, give the same bits (see src/kinematics/hrm_kernels.cpp). No errno
# from sqrt either: with it GCC cannot vectorise the backbone inverse's lane loops.
# src/envelope/envelope_kernels.cpp likewise (its AVX2/AVX-512 loops equal the scalar CornerEnvelope::e2).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/kinematics/hrm_kernels.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/envelope/envelope_kernels.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>;$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>")
add_library(hrmplan::hrmplan ALIAS hrmplan)
if(HRMPLAN_BUILD_FUZZERS)
  target_compile_options(hrmplan PRIVATE -fsanitize=fuzzer-no-link)
endif()
set_target_properties(hrmplan PROPERTIES
  POSITION_INDEPENDENT_CODE ON   # it is linked into the Python module
  EXPORT_NAME hrmplan)
target_include_directories(hrmplan PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(hrmplan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # "core/detail/isa_dispatch.hpp"
target_compile_features(hrmplan PUBLIC cxx_std_17)
target_compile_definitions(hrmplan PRIVATE HRMPLAN_VERSION_STRING="${PROJECT_VERSION}")
# FCL and JSON types never appear in public headers, so they are private link dependencies.
target_link_libraries(hrmplan
  PUBLIC Eigen3::Eigen
  PRIVATE fcl nlohmann_json::nlohmann_json $<BUILD_INTERFACE:hrmplan_warnings>)

include(CMakePackageConfigHelpers)

# The C++ package (library, headers, CMake config) is the "devel" install component. The Python
# wheel installs only the "python" component (pyproject.toml: install.components), so one build tree
# can serve both the wheel and the C++ suite, whose downstream_find_package test installs this.
install(TARGETS hrmplan EXPORT hrmplanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/hrmplan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel)
set(HRMPLAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hrmplan)
install(EXPORT hrmplanTargets NAMESPACE hrmplan:: DESTINATION ${HRMPLAN_CMAKE_DIR} COMPONENT devel)
configure_package_config_file(cmake/hrmplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hrmplanConfig.cmake
  INSTALL_DESTINATION ${HRMPLAN_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hrmplanConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hrmplanConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hrmplanConfigVersion.cmake
        DESTINATION ${HRMPLAN_CMAKE_DIR} COMPONENT devel)

if(HRMPLAN_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HRMPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(HRMPLAN_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(HRMPLAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
