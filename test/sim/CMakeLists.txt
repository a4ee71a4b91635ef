# Mirrors sim/: one test binary per sim library.
add_subdirectory(terrain)
add_subdirectory(render)
add_subdirectory(sensors)
sirvio_add_module_tests(sim DEPS sirvio_sim)
