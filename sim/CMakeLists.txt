sirvio_add_module(sim DEPS sirvio_core GDAL::GDAL)
