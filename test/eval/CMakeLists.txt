sirvio_add_module_tests(eval DEPS sirvio_eval)
