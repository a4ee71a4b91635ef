cmake_minimum_required(VERSION 3.25)
project(sirvio VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SIRVIO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIRVIO_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(SIRVIO_BUILD_TESTS "Build the GoogleTest suites in test/" ON)
option(SIRVIO_ASSERTIONS "Keep assert() and Eigen's checks in Release builds" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Release keeps assertions unless asked otherwise: tests must see a broken invariant.
if(SIRVIO_ASSERTIONS)
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(SIRVIO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan and switches to its own
  # aligned allocator, while Debian's prebuilt libceres allocates the plain way: matrices that
  # cross the library boundary (ceres::GradientChecker's results) would then be freed with the
  # wrong allocator. glibc's malloc is 16-byte aligned on x86-64, so keep Eigen's normal path.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video features2d calib3d)
find_package(Ceres 2.1 REQUIRED)
find_package(GDAL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
find_package(gflags REQUIRED)
find_package(glog QUIET CONFIG)
if(NOT TARGET glog::glog)
  pkg_check_modules(GLOG REQUIRED IMPORTED_TARGET libglog)
  add_library(glog::glog ALIAS PkgConfig::GLOG)
endif()

include(cmake/SirvioModule.cmake)

# One library target per module (docs/architecture.md, "Modules and targets"), in dependency order.
foreach(module core frontend factors backend_ekf backend_sliding sim eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

add_subdirectory(apps)

if(SIRVIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(SIRVIO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
