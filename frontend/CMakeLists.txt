sirvio_add_module(frontend DEPS sirvio_core ${OpenCV_LIBS})
