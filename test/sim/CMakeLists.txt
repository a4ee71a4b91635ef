sirvio_add_module_tests(sim DEPS sirvio_sim)
