sirvio_add_module(backend_ekf DEPS sirvio_factors sirvio_core ${OpenCV_LIBS})
