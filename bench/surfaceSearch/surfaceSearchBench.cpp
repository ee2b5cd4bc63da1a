// Nearest-point queries per second: SurfaceSearch (BVH) on 1 and all threads against
// brute force over every triangle, on the largest surface in ../shared/cases (or the
// file given). Queries: points near the surface (what the octree and the fitting ask)
// and points spread over the bounding box.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <random>
#include <string>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include "core/Log.hpp"
#include "surface/SurfaceIO.hpp"
#include "surface/SurfaceSearch.hpp"

using namespace pm;
namespace fs = std::filesystem;

namespace
{
// The shared surface with the most triangles (file size would pick ascii STL over
// more triangles in a compact format).
fs::path largestSharedSurface()
{
    fs::path best;
    label most = -1;
    const fs::path cases = fs::path(PM_SHARED_DIR) / "cases";
    if (!fs::exists(cases)) return best;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(cases))
    {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".stl" || ext == ".obj" || ext == ".fms"))
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files)
    {
        const label n = readSurface(f).nTriangles();
        if (n > most)
        {
            most = n;
            best = f;
        }
    }
    return best;
}

// Queries per second of f over the points, with `threads` threads; cpuRate is per
// second of CPU time (all threads), which a loaded machine distorts much less.
template <class F>
double rate(const std::vector<Point>& pts, int threads, F&& f, double& checksum,
            double* cpuRate = nullptr)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<double> d(pts.size());
    Timer t;
    const std::clock_t c0 = std::clock();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pts.size(), 1024),
                      [&](const tbb::blocked_range<size_t>& r)
                      {
                          for (size_t i = r.begin(); i != r.end(); ++i) d[i] = f(pts[i]);
                      });
    const double s = t.seconds();
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    if (cpuRate) *cpuRate = cpu > 0 ? pts.size() / cpu : 0.0;
    checksum = 0;
    for (double x : d) checksum += x;
    return pts.size() / s;
}
std::string loadAverage()
{
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    char buf[128] = "unknown";
    if (f)
    {
        if (!std::fgets(buf, sizeof(buf), f)) std::snprintf(buf, sizeof(buf), "unknown");
        std::fclose(f);
    }
    std::string s(buf);
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
}
} // namespace

int main(int argc, char** argv)
{
    setInfoQuiet(true);
    const fs::path file = argc > 1 ? fs::path(argv[1]) : largestSharedSurface();
    const size_t nQueries = argc > 2 ? std::stoul(argv[2]) : 2000000;
    if (file.empty())
    {
        std::fprintf(stderr,
                     "bench_surfaceSearch: no surface (../shared/cases absent); pass one\n");
        return 1;
    }
    const TriSurface s = readSurface(file);
    Timer build;
    const SurfaceSearch search(s);
    const double buildSeconds = build.seconds();
    const int maxThreads = tbb::info::default_concurrency();

    const BoundBox bb = s.bounds();
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Point> near(nQueries), spread(nQueries);
    for (size_t i = 0; i < nQueries; ++i)
    {
        const label t = static_cast<label>(rng() % s.nTriangles());
        near[i] = s.centre(t) + 0.01 * bb.mag() * Vector(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        for (int d = 0; d < 3; ++d) spread[i][d] = bb.min[d] + (1.2 * u(rng) - 0.1) * bb.span()[d];
    }
    const std::vector<Point> fewNear(near.begin(), near.begin() + std::min<size_t>(nQueries, 2000));
    const std::vector<Point> fewSpread(spread.begin(),
                                       spread.begin() + std::min<size_t>(nQueries, 2000));

    std::printf(
        "surface %s: %d triangles, %d points; BVH %d nodes built in %.3f s; %d threads available\n",
        file.string().c_str(), s.nTriangles(), s.nPoints(), search.nNodes(), buildSeconds,
        maxThreads);
    std::printf("%-28s %-8s %10s %14s %16s\n", "method", "threads", "queries", "queries/s",
                "queries/CPU-s");
    auto row =
        [&](const char* name, int threads, const std::vector<Point>& pts, auto&& f, double& sum)
    {
        double cpuRate = 0;
        const double r = rate(pts, threads, f, sum, &cpuRate);
        std::printf("%-28s %-8d %10zu %14.0f %16.0f\n", name, threads, pts.size(), r, cpuRate);
        return r;
    };
    auto fast = [&](const Point& p) { return search.nearest(p).distanceSqr; };
    auto slow = [&](const Point& p) { return search.nearestBruteForce(p).distanceSqr; };
    double a, b, c, d, r2 = 0, rb = 0;
    for (const int th : {1, maxThreads}) r2 = row("BVH, near surface", th, near, fast, a);
    for (const int th : {1, maxThreads}) row("BVH, over bounding box", th, spread, fast, b);
    for (const int th : {1, maxThreads})
        rb = row("brute force, near surface", th, fewNear, slow, c);
    for (const int th : {1, maxThreads}) row("brute force, bounding box", th, fewSpread, slow, d);
    // The same answers on the brute-force subsets: triangle, point and distance, exactly.
    label differ = 0;
    for (const auto* pts : {&fewNear, &fewSpread})
        for (const Point& p : *pts)
        {
            const NearestHit x = search.nearest(p), y = search.nearestBruteForce(p);
            differ +=
                x.triangle != y.triangle || x.point != y.point || x.distanceSqr != y.distanceSqr;
        }
    std::printf("load average (the machine is shared): %s\n", loadAverage().c_str());
    std::printf("BVH / brute force speed-up (near, %d threads): %.0fx; %zu answers compared with "
                "brute force (triangle, point, distance): %s\n",
                maxThreads, r2 / rb, fewNear.size() + fewSpread.size(),
                differ == 0 ? "all identical" : (std::to_string(differ) + " DIFFER").c_str());
    (void)c;
    (void)d;
    return differ == 0 ? 0 : 2;
}
