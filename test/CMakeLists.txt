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

# Harnesses for every reader: libFuzzer programs with SIRVIO_FUZZ, otherwise replay tests.
add_subdirectory(fuzz)
