sirvio_add_module(core DEPS Eigen3::Eigen ${OpenCV_LIBS} PkgConfig::YAMLCPP glog::glog)
