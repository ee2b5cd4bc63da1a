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

    bool found(const std::string& name) const;
    std::optional<std::string> option(const std::string& name) const;
    double optionScalar(const std::string& name, double deflt) const;
    const std::vector<std::string>& arguments() const { return arguments_; }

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
};

// main() of every utility: return runUtility(argc, argv, args, [&](const ArgList&){...});
// Prints the banner, honours -threads N (oneTBB global_control), catches FatalError
// ("--> FOAM FATAL ERROR: ..." with file and line, exit 1) and std::exception.
int runUtility(int argc, char** argv, ArgList& args, const std::function<int(const ArgList&)>& body);
} // namespace pm
