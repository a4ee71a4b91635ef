sirvio_add_module(sim_terrain DEPS sirvio_core GDAL::GDAL)
