# End-to-end tests of the programs: they run the built binaries.
sirvio_add_module_tests(apps DEPS sirvio_sim)
if(TARGET sirvio_apps_tests)
  add_dependencies(sirvio_apps_tests sirvio_run sirvio_mc)
  target_compile_definitions(sirvio_apps_tests PRIVATE
    SIRVIO_RUN_BINARY="$<TARGET_FILE:sirvio_run>"
    SIRVIO_MC_BINARY="$<TARGET_FILE:sirvio_mc>")
endif()
