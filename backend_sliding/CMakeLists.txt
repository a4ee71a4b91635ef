sirvio_add_module(backend_sliding DEPS sirvio_factors sirvio_core Ceres::ceres glog::glog)
