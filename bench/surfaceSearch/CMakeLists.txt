# bench/surfaceSearch: nearest-point queries per second of SurfaceSearch against brute
# force on the largest shared surface. Added from the top level with
#   add_subdirectory(bench/surfaceSearch)
# Run: <build>/bin/bench_surfaceSearch [surface] [nQueries]
add_executable(bench_surfaceSearch surfaceSearchBench.cpp)
target_link_libraries(bench_surfaceSearch PRIVATE pm_surface)
target_compile_definitions(bench_surfaceSearch PRIVATE PM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
