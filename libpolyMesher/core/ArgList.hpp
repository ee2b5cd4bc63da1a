// ArgList: OpenFOAM-style command-line options for the utilities (-case DIR,
// -help, boolean flags and options with a value), and runUtility(), which prints the
// banner, runs the body and turns a FatalError into an OpenFOAM-like message and a
// non-zero exit.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pm
{
class ArgList
{
public:
    ArgList(std::string utility, std::string synopsis);

    // Declare options before parse(). A flag takes no value; an option takes one.
    void addFlag(const std::string& name, const std::string& help);
    void addOption(const std::string& name, const std::string& valueName, const std::string& help);
    void addArgument(const std::string& name, const std::string& help); // positional

    // Parses argv; -help prints usage and returns false (exit 0). Unknown options
    // and missing values are fatal. -case and -threads N are always available.
    bool parse(int argc, char** argv);

    // Names without the leading '-' ("allGeometry"); a leading '-' is accepted too.
    bool found(const std::string& name) const;
    std::optional<std::string> option(const std::string& name) const;
    // The option's value as a number; deflt when absent, fatal when not a number.
    double optionScalar(const std::string& name, double deflt) const;
    long optionLabel(const std::string& name, long deflt) const;
    const std::vector<std::string>& arguments() const { return arguments_; }
    // -threads N; 0 when not given (oneTBB's default: all cores).
    int threads() const { return threads_; }
    // The command line as given, for the banner's "Exec" line.
    const std::string& commandLine() const { return commandLine_; }

    const std::filesystem::path& caseDir() const { return caseDir_; } // default "."
    const std::string& utility() const { return utility_; }
    std::string usage() const;

private:
    struct OptionSpec
    {
        std::string valueName; // empty for flags
        std::string help;
    };
    std::string utility_;
    std::string synopsis_;
    std::map<std::string, OptionSpec> specs_;
    std::vector<std::pair<std::string, std::string>> positional_;
    std::map<std::string, std::string> values_;
    std::vector<std::string> arguments_;
    std::filesystem::path caseDir_ = ".";
    int threads_ = 0;
    std::string commandLine_;
};

// main() of every utility: return runUtility(argc, argv, args, [&](const ArgList&){...});
// Prints the banner, honours -threads N (oneTBB global_control), catches FatalError
// ("--> FOAM FATAL ERROR: ..." with file and line, exit 1) and std::exception.
// Prints "ExecutionTime", peak memory and "End" after a body that returns (whatever it
// returns, like OpenFOAM); the exit code is the body's.
int runUtility(int argc, char** argv, ArgList& args,
               const std::function<int(const ArgList&)>& body);

// The "--> FOAM FATAL ERROR:" block runUtility prints (to stderr), for tests and for
// utilities that catch errors themselves.
std::string fatalErrorText(const std::string& message, const std::string& file, int line);
} // namespace pm
