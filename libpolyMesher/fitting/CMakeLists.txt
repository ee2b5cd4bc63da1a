pm_module(fitting DEPENDS core geometry mesh quality surface LIBS TBB::tbb)
