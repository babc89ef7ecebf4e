# The compiled module hrmplan._core. Bindings are split per area: module.cpp calls bind_<area>(m).
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 3 CONFIG REQUIRED)

file(GLOB HRMPLAN_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_core ${HRMPLAN_BINDING_SOURCES})
target_link_libraries(_core PRIVATE hrmplan hrmplan_warnings)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION ${SKBUILD_PROJECT_NAME} COMPONENT python)
endif()
