pm_module(geometry DEPENDS core LIBS Eigen3::Eigen)
