sirvio_add_module(factors DEPS sirvio_core Ceres::ceres)
