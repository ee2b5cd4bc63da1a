#include "core/Log.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <sstream>
#include <streambuf>

namespace pm
{
namespace
{
class NullBuffer : public std::streambuf
{
protected:
    int overflow(int c) override { return c; }
};

NullBuffer nullBuffer;
std::ostream nullStream(&nullBuffer);

// Writes through to std::cout's buffer and flushes it at every end of line, so a log
// piped to a file or to tee shows each line when it is written (OpenFOAM's Info does
// the same), not when a 4 KiB buffer fills.
class LineFlushBuffer : public std::streambuf
{
protected:
    int overflow(int c) override
    {
        if (c == traits_type::eof()) return traits_type::not_eof(c);
        std::streambuf* out = std::cout.rdbuf();
        const int r = out->sputc(static_cast<char>(c));
        if (c == '\n') out->pubsync();
        return r;
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        std::streambuf* out = std::cout.rdbuf();
        const std::streamsize r = out->sputn(s, n);
        if (std::char_traits<char>::find(s, static_cast<std::size_t>(n), '\n')) out->pubsync();
        return r;
    }
    int sync() override { return std::cout.rdbuf()->pubsync(); }
};

LineFlushBuffer lineFlushBuffer;
std::ostream infoStream(&lineFlushBuffer);
bool quietInfo = false;
std::atomic<std::int64_t> nWarnings{0};
std::mutex outputMutex;
} // namespace

std::ostream& info()
{
    return quietInfo ? nullStream : infoStream;
}

void setInfoQuiet(bool quiet)
{
    quietInfo = quiet;
}

void warning(const std::string& message)
{
    ++nWarnings;
    std::lock_guard<std::mutex> lock(outputMutex);
    std::cout.flush();
    std::cerr << "--> polyMesher Warning : " << message << '\n';
}

std::int64_t warningCount()
{
    return nWarnings.load();
}

void restartWithHugePages(char** argv)
{
    if (std::getenv("GLIBC_TUNABLES") || std::getenv("PM_NO_HUGEPAGES")) return;
    if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
    execv("/proc/self/exe", argv); // returns only if it failed: carry on as we are
    unsetenv("GLIBC_TUNABLES");
}

std::int64_t peakMemoryBytes()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<std::int64_t>(usage.ru_maxrss) * 1024; // Linux reports KiB
}

std::string formatBytes(std::int64_t bytes)
{
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    double value = static_cast<double>(bytes);
    int unit = 0;
    while (value >= 1024.0 && unit < 4)
    {
        value /= 1024.0;
        ++unit;
    }
    char text[64];
    // Two decimals in GiB: a tenth of a GiB is 50 bytes per cell on a 2 M cell mesh.
    const char* format = unit == 0 ? "%.0f %s" : unit >= 3 ? "%.2f %s" : "%.1f %s";
    std::snprintf(text, sizeof text, format, value, units[unit]);
    return text;
}

Progress::Progress(std::string what, std::int64_t total, std::int64_t minTotal)
    : what_(std::move(what)), total_(total), active_(total >= minTotal && !quietInfo)
{
    if (active_)
    {
        std::lock_guard<std::mutex> lock(outputMutex);
        std::cout << "    " << what_ << ":" << std::flush;
    }
}

Progress::~Progress()
{
    if (active_)
    {
        std::lock_guard<std::mutex> lock(outputMutex);
        std::cout << " done" << std::endl;
    }
}

void Progress::advance(std::int64_t n)
{
    if (!active_) return;
    const std::int64_t done = done_.fetch_add(n) + n;
    const int tenths = static_cast<int>(std::min<std::int64_t>(10, done * 10 / total_));
    if (tenths <= printedTenths_.load()) return;
    // Decide and print under the lock, so that the figures come out in order.
    std::lock_guard<std::mutex> lock(outputMutex);
    if (tenths <= printedTenths_.load()) return;
    printedTenths_.store(tenths);
    std::cout << ' ' << tenths * 10 << '%' << std::flush;
}
} // namespace pm
