sirvio_add_module(sim_render DEPS sirvio_sim_terrain sirvio_core)
# Value-safe flags that let the per-pixel shading loop vectorize (sim/render/shading_kernel.cc).
set_source_files_properties(shading_kernel.cc PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
