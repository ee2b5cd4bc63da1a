pm_module(layers DEPENDS core geometry mesh quality fitting LIBS TBB::tbb)
