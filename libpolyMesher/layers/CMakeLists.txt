pm_module(layers DEPENDS core geometry mesh quality LIBS TBB::tbb)
