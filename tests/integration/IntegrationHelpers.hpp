// What the integration tests share: running a utility and capturing its output, reading
// a file whole, the bytes of a case's polyMesh (for 1-versus-2-thread comparisons), and
// a number out of a log by regex.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace pm::itest
{
struct CommandResult
{
    int status = 0;
    std::string output;
};

// Runs command through the shell, stderr merged into the output.
inline CommandResult run(const std::string& command)
{
    CommandResult r;
    FILE* p = popen((command + " 2>&1").c_str(), "r");
    if (!p) return {-1, "popen failed"};
    char buffer[4096];
    while (fgets(buffer, sizeof buffer, p)) r.output += buffer;
    const int status = pclose(p);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

inline std::string readAll(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// The five files of caseDir/constant/polyMesh, concatenated.
inline std::string polyMeshBytes(const std::filesystem::path& caseDir)
{
    std::string all;
    for (const char* f : {"points", "faces", "owner", "neighbour", "boundary"})
        all += readAll(caseDir / "constant" / "polyMesh" / f);
    return all;
}

// The first capture group of pattern in log as a number, or -1 if it does not match.
inline double figure(const std::string& log, const std::string& pattern)
{
    std::smatch m;
    if (!std::regex_search(log, m, std::regex(pattern))) return -1;
    return std::stod(m[1]);
}
} // namespace pm::itest
