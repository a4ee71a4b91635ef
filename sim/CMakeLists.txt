# sim/ is four libraries in one-way order (docs/architecture.md): terrain (the only GDAL user),
# then render and sensors (each on terrain), then the top level (streams, datasets, track truth).
add_subdirectory(terrain)
add_subdirectory(render)
add_subdirectory(sensors)
sirvio_add_module(sim DEPS sirvio_sim_sensors sirvio_sim_render sirvio_sim_terrain sirvio_core)
