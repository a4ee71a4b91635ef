# Command-line programs: thin, each parses flags and calls the library. Each program has a
# fragment NAME.cmake beside its NAME.cc, so adding one needs no edit here.
file(GLOB app_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(list ${app_lists})
  include(${list})
endforeach()
