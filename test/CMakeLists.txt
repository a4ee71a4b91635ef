find_package(GTest REQUIRED)
include(GoogleTest)

add_library(sirvio_test_support INTERFACE)
target_include_directories(sirvio_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sirvio_test_support INTERFACE Eigen3::Eigen GTest::gtest)

# Test folders mirror the source tree; each is added once its module exists.
foreach(module core frontend factors backend_ekf backend_sliding sim eval apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The include layering of docs/architecture.md's module table, and a test of that check on
# temporary trees with planted bad includes.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layering.py
          --root ${PROJECT_SOURCE_DIR})
add_test(NAME layering_check_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_layering_test.py)
set_tests_properties(layering layering_check_test PROPERTIES LABELS layering)
