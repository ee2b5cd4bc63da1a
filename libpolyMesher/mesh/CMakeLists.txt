pm_module(mesh DEPENDS core geometry LIBS TBB::tbb ZLIB::ZLIB)
