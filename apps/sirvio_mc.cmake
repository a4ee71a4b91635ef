add_executable(sirvio_mc ${CMAKE_CURRENT_LIST_DIR}/sirvio_mc.cc)
target_link_libraries(sirvio_mc PRIVATE sirvio_eval gflags glog::glog PkgConfig::YAMLCPP)
target_compile_definitions(sirvio_mc PRIVATE SIRVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
