pm_module(fitting DEPENDS core geometry mesh surface LIBS TBB::tbb)
