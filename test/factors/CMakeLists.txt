sirvio_add_module_tests(factors DEPS sirvio_factors GTest::gmock)
