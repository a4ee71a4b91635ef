# The target is sirvio_sim_app because the library of sim/ is already called sirvio_sim;
# the program is still built as apps/sirvio_sim.
add_executable(sirvio_sim_app ${CMAKE_CURRENT_LIST_DIR}/sirvio_sim.cc)
set_target_properties(sirvio_sim_app PROPERTIES OUTPUT_NAME sirvio_sim)
target_link_libraries(sirvio_sim_app PRIVATE sirvio_sim gflags)
