add_executable(sirvio_track ${CMAKE_CURRENT_LIST_DIR}/sirvio_track.cc)
target_link_libraries(sirvio_track PRIVATE sirvio_frontend sirvio_sim sirvio_core gflags ${OpenCV_LIBS})
