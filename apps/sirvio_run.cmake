add_executable(sirvio_run ${CMAKE_CURRENT_LIST_DIR}/sirvio_run.cc)
target_link_libraries(sirvio_run PRIVATE sirvio_eval gflags glog::glog)
target_compile_definitions(sirvio_run PRIVATE SIRVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
