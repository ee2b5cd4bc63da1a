// TestScratch: where a test process writes its files. Everything goes under one directory
// per process (tests run in parallel processes), which is removed when every test of the
// process passed and kept for inspection when one failed. Before, each test left its case
// directories behind: 57 GB in /tmp after a few days of runs.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace pm::test
{
inline std::filesystem::path scratchRoot()
{
    return std::filesystem::temp_directory_path() / ("pm_test_" + std::to_string(::getpid()));
}

class ScratchRootCleanup : public ::testing::Environment
{
public:
    void TearDown() override
    {
        if (!::testing::UnitTest::GetInstance()->Passed()) return;
        std::error_code ec;
        std::filesystem::remove_all(scratchRoot(), ec);
    }
};
inline ::testing::Environment* const scratchRootCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchRootCleanup);

// A path under the process's scratch root (which exists); the leaf itself is not created.
inline std::filesystem::path scratchPath(const std::string& leaf)
{
    std::filesystem::create_directories(scratchRoot());
    return scratchRoot() / leaf;
}
} // namespace pm::test
