# sirvio_add_module(NAME DEPS ...): the library target sirvio_NAME from every .cc in the
# module's folder. Sources are globbed so that adding a file to a module needs no edit here.
function(sirvio_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  add_library(sirvio_${name} ${sources})
  target_include_directories(sirvio_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sirvio_${name} PUBLIC ${ARG_DEPS})
endfunction()

# sirvio_add_module_tests(NAME DEPS ...): one GoogleTest binary sirvio_NAME_tests from every
# *_test.cc in the current test folder; each test case becomes a CTest test.
function(sirvio_add_module_tests name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(sirvio_${name}_tests ${sources})
  target_link_libraries(sirvio_${name}_tests PRIVATE sirvio_test_support ${ARG_DEPS} GTest::gtest_main)
  target_compile_definitions(sirvio_${name}_tests PRIVATE
    SIRVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(sirvio_${name}_tests
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${name})
endfunction()

# sirvio_add_benchmark(NAME DEPS ...): a Google Benchmark program from NAME.cc.
function(sirvio_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()
