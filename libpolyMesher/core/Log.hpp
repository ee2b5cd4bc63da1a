// OpenFOAM-like logging: Info for the report, warning() for recoverable problems,
// Timer and peak memory for the figures every stage prints, Progress for long loops.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace pm
{
// The report stream: stdout, flushed at every end of line. Utilities may silence it
// with setInfoQuiet(true).
std::ostream& info();
void setInfoQuiet(bool quiet);

// "--> polyMesher Warning : <message>" on stderr; counted so a run can say how many.
void warning(const std::string& message);
std::int64_t warningCount();

// First-touch page faults on large flat arrays cost more than the work itself in a
// virtual machine; glibc puts big allocations on huge pages when started with
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1. Call first thing in main(): re-executes the
// program once with it set, unless the user set GLIBC_TUNABLES or PM_NO_HUGEPAGES.
void restartWithHugePages(char** argv);

// Peak resident memory of this process so far, in bytes (getrusage).
std::int64_t peakMemoryBytes();
// "123.4 MiB" style text for byte counts.
std::string formatBytes(std::int64_t bytes);

class Timer
{
public:
    Timer() : start_(std::chrono::steady_clock::now()) {}
    double seconds() const
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    void reset() { start_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point start_;
};

// Thread-safe progress for a loop of known length: prints "    <what>: 10% 20% ..."
// as the count crosses each tenth. Silent for short loops (below minTotal items).
class Progress
{
public:
    Progress(std::string what, std::int64_t total, std::int64_t minTotal = 200000);
    ~Progress();
    void advance(std::int64_t n = 1);

private:
    std::string what_;
    std::int64_t total_;
    bool active_;
    std::atomic<std::int64_t> done_{0};
    std::atomic<int> printedTenths_{0};
};
} // namespace pm
