// Log: formatBytes, Progress, warnings and FatalError's what().
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"

using namespace pm;

TEST(Log, FormatBytes)
{
    EXPECT_EQ(formatBytes(0), "0 B");
    EXPECT_EQ(formatBytes(1023), "1023 B");
    EXPECT_EQ(formatBytes(1024), "1.0 KiB");
    EXPECT_EQ(formatBytes(1536), "1.5 KiB");
    EXPECT_EQ(formatBytes(std::int64_t(5) << 20), "5.0 MiB");
    EXPECT_EQ(formatBytes(std::int64_t(3) << 30), "3.00 GiB");
    EXPECT_EQ(formatBytes(std::int64_t(2) << 40), "2.00 TiB");
}

TEST(Log, PeakMemoryIsPositive)
{
    EXPECT_GT(peakMemoryBytes(), 1 << 20);
}

TEST(Log, ProgressPrintsTenthsOnlyForLongLoops)
{
    testing::internal::CaptureStdout();
    {
        Progress progress("cells", 100, 10);
        for (int i = 0; i < 100; ++i) progress.advance();
    }
    std::string out = testing::internal::GetCapturedStdout();
    EXPECT_EQ(out, "    cells: 10% 20% 30% 40% 50% 60% 70% 80% 90% 100% done\n");

    testing::internal::CaptureStdout();
    {
        Progress progress("short", 100); // below the default minimum: silent
        progress.advance(100);
    }
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "");

    testing::internal::CaptureStdout();
    {
        Progress progress("jump", 10, 1);
        progress.advance(5);
        progress.advance(5);
    }
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "    jump: 50% 100% done\n");
}

TEST(Log, WarningsAreCounted)
{
    const auto before = warningCount();
    testing::internal::CaptureStderr();
    warning("something odd");
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(warningCount(), before + 1);
    EXPECT_EQ(err, "--> polyMesher Warning : something odd\n");
}

TEST(Log, QuietInfo)
{
    testing::internal::CaptureStdout();
    setInfoQuiet(true);
    info() << "hidden";
    setInfoQuiet(false);
    info() << "shown";
    EXPECT_EQ(testing::internal::GetCapturedStdout(), "shown");
}

namespace
{
// Records what reaches it and how often it is flushed.
class SyncCounter : public std::stringbuf
{
public:
    int nSyncs = 0;

protected:
    int sync() override
    {
        ++nSyncs;
        return std::stringbuf::sync();
    }
};
} // namespace

TEST(Log, InfoFlushesAtEveryEndOfLine)
{
    SyncCounter sink;
    std::streambuf* saved = std::cout.rdbuf(&sink);
    info() << "first line\n";
    const int afterFirst = sink.nSyncs;
    info() << "no end yet" << 42;
    const int afterPartial = sink.nSyncs;
    info() << '\n';
    const int afterSecond = sink.nSyncs;
    std::cout.rdbuf(saved);
    EXPECT_EQ(sink.str(), "first line\nno end yet42\n");
    EXPECT_EQ(afterFirst, 1);
    EXPECT_EQ(afterPartial, 1);
    EXPECT_EQ(afterSecond, 2);
}

TEST(Error, WhatNamesFileAndLine)
{
    const FatalError e("bad value", "system/meshDict", 7);
    EXPECT_STREQ(e.what(), "system/meshDict:7: bad value");
    EXPECT_EQ(e.message(), "bad value");
    EXPECT_EQ(e.file(), "system/meshDict");
    EXPECT_EQ(e.line(), 7);
    EXPECT_STREQ(FatalError("plain").what(), "plain");
    EXPECT_STREQ(FatalError("no line", "f").what(), "f: no line");
    EXPECT_THROW(fatal("x"), FatalError);
}
