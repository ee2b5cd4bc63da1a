pm_module(core LIBS TBB::tbb ZLIB::ZLIB Threads::Threads)
