sirvio_add_module_tests(core DEPS sirvio_core)
