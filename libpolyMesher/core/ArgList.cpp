#include "core/ArgList.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <new>
#include <sstream>

#include "core/Error.hpp"
#include "core/Log.hpp"
#include "core/Version.hpp"

namespace pm
{
namespace
{
std::string stripDashes(const std::string& name)
{
    std::size_t start = 0;
    while (start < name.size() && start < 2 && name[start] == '-') ++start;
    return name.substr(start);
}

bool looksLikeNumber(const std::string& arg)
{
    return arg.size() > 1 && arg[0] == '-' && ((arg[1] >= '0' && arg[1] <= '9') || arg[1] == '.');
}

// Quotes an argument for the "Exec" line when it holds spaces.
std::string shellWord(const std::string& arg)
{
    if (!arg.empty() && arg.find_first_of(" \t\"'") == std::string::npos) return arg;
    return "'" + arg + "'";
}
} // namespace

ArgList::ArgList(std::string utility, std::string synopsis)
    : utility_(std::move(utility)), synopsis_(std::move(synopsis))
{
    specs_["case"] = {"dir", "case directory (default: the current directory)"};
    specs_["threads"] = {"N", "number of threads (default: all cores)"};
    specs_["help"] = {"", "print this usage and exit"};
}

void ArgList::addFlag(const std::string& name, const std::string& help)
{
    specs_[stripDashes(name)] = {"", help};
}

void ArgList::addOption(const std::string& name, const std::string& valueName,
                        const std::string& help)
{
    specs_[stripDashes(name)] = {valueName.empty() ? "value" : valueName, help};
}

void ArgList::addArgument(const std::string& name, const std::string& help)
{
    positional_.emplace_back(name, help);
}

std::string ArgList::usage() const
{
    std::ostringstream out;
    out << "\nUsage: " << utility_ << " [OPTIONS]";
    for (const auto& [name, help] : positional_) out << " <" << name << ">";
    out << "\n";
    if (!positional_.empty())
    {
        out << "arguments:\n";
        for (const auto& [name, help] : positional_)
            out << "  " << std::left << std::setw(20) << ("<" + name + ">") << help << "\n";
    }
    out << "options:\n";
    for (const auto& [name, spec] : specs_)
    {
        std::string left = "-" + name;
        if (!spec.valueName.empty()) left += " <" + spec.valueName + ">";
        out << "  " << std::left << std::setw(20) << left;
        if (left.size() >= 20) out << "\n  " << std::string(20, ' ');
        out << spec.help << "\n";
    }
    if (!synopsis_.empty()) out << "\n" << synopsis_ << "\n";
    out << "\npolyMesher " << polyMesherVersionString << "\n";
    return out.str();
}

bool ArgList::parse(int argc, char** argv)
{
    values_.clear();
    arguments_.clear();
    commandLine_ = utility_;
    for (int i = 1; i < argc; ++i) commandLine_ += " " + shellWord(argv[i]);

    for (int i = 1; i < argc; ++i)
    {
        const std::string arg = argv[i];
        if (arg.size() < 2 || arg[0] != '-' || looksLikeNumber(arg))
        {
            arguments_.push_back(arg);
            continue;
        }
        const std::string name = stripDashes(arg);
        if (name == "help" || name == "h")
        {
            std::cout << usage() << std::flush;
            return false;
        }
        const auto spec = specs_.find(name);
        if (spec == specs_.end())
        {
            std::string valid;
            for (const auto& [n, s] : specs_)
                valid += "\n    -" + n + (s.valueName.empty() ? "" : " <" + s.valueName + ">");
            fatal("unknown option '" + arg + "' for " + utility_ + "; valid options are:" + valid);
        }
        if (spec->second.valueName.empty())
            values_[name] = "";
        else
        {
            if (i + 1 >= argc)
                fatal("option '" + arg + "' of " + utility_ + " needs a value <" +
                      spec->second.valueName + ">");
            values_[name] = argv[++i];
        }
    }
    if (arguments_.size() != positional_.size())
    {
        std::string expected;
        for (const auto& [name, help] : positional_) expected += " <" + name + ">";
        std::string given;
        for (const std::string& a : arguments_) given += " '" + a + "'";
        fatal(utility_ + " expects " + std::to_string(positional_.size()) + " argument(s)" +
              (expected.empty() ? "" : " (" + expected.substr(1) + ")") + ", found " +
              std::to_string(arguments_.size()) + (given.empty() ? "" : ":" + given));
    }
    caseDir_ = ".";
    if (const auto dir = option("case"))
    {
        std::error_code ec;
        if (dir->empty() || !std::filesystem::is_directory(*dir, ec))
            fatal("case directory '" + *dir + "' does not exist");
        caseDir_ = *dir;
    }
    threads_ = 0;
    if (found("threads"))
    {
        const long n = optionLabel("threads", 0);
        if (n < 1 || n > 4096)
            fatal("option -threads needs a positive number of threads, found '" +
                  *option("threads") + "'");
        threads_ = static_cast<int>(n);
    }
    return true;
}

bool ArgList::found(const std::string& name) const
{
    return values_.count(stripDashes(name)) > 0;
}

std::optional<std::string> ArgList::option(const std::string& name) const
{
    const auto it = values_.find(stripDashes(name));
    if (it == values_.end()) return std::nullopt;
    return it->second;
}

double ArgList::optionScalar(const std::string& name, double deflt) const
{
    const auto value = option(name);
    if (!value) return deflt;
    char* end = nullptr;
    const double number = std::strtod(value->c_str(), &end);
    if (value->empty() || *end != '\0' || !std::isfinite(number))
        fatal("option -" + stripDashes(name) + " needs a number, found '" + *value + "'");
    return number;
}

long ArgList::optionLabel(const std::string& name, long deflt) const
{
    const auto value = option(name);
    if (!value) return deflt;
    long number = 0;
    const auto result = std::from_chars(value->data(), value->data() + value->size(), number);
    if (value->empty() || result.ec != std::errc() || result.ptr != value->data() + value->size())
        fatal("option -" + stripDashes(name) + " needs an integer, found '" + *value + "'");
    return number;
}

std::string fatalErrorText(const std::string& message, const std::string& file, int line)
{
    std::string text = "\n--> FOAM FATAL ERROR: \n" + message + "\n\n";
    if (!file.empty())
    {
        text += "    From file: " + file + "\n";
        if (line > 0) text += "    line " + std::to_string(line) + "\n";
        text += "\n";
    }
    text += "FOAM exiting\n\n";
    return text;
}

namespace
{
void printBanner(const ArgList& args, int nThreads)
{
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    char date[32];
    char clock[32];
    std::strftime(date, sizeof date, "%b %d %Y", &local);
    std::strftime(clock, sizeof clock, "%H:%M:%S", &local);
    char host[256] = "unknown";
    gethostname(host, sizeof host - 1);
    std::error_code ec;
    const auto absolute = std::filesystem::absolute(args.caseDir(), ec).lexically_normal();
    std::string caseText = absolute.string();
    if (caseText.size() > 1 && caseText.back() == '/') caseText.pop_back();

    std::ostream& out = info();
    out << "/*---------------------------------------------------------------------------*\\\n"
        << "  polyMesher " << polyMesherVersionString
        << ": inside-out polyhedral meshes for OpenFOAM\n"
        << "\\*---------------------------------------------------------------------------*/\n"
        << "Build    : polyMesher " << polyMesherVersionString << "\n"
        << "Exec     : " << args.commandLine() << "\n"
        << "Date     : " << date << "\n"
        << "Time     : " << clock << "\n"
        << "Host     : " << host << "\n"
        << "PID      : " << ::getpid() << "\n"
        << "Case     : " << caseText << "\n"
        << "nThreads : " << nThreads << "\n"
        << "\n";
}

void printFatal(const std::string& message, const std::string& file, int line)
{
    info().flush();
    std::cout.flush();
    std::cerr << fatalErrorText(message, file, line) << std::flush;
}
} // namespace

int runUtility(int argc, char** argv, ArgList& args, const std::function<int(const ArgList&)>& body)
{
    const Timer timer;
    try
    {
        if (!args.parse(argc, argv)) return 0;
        std::optional<tbb::global_control> control;
        if (args.threads() > 0)
            control.emplace(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(args.threads()));
        const int nThreads = args.threads() > 0 ? args.threads() : tbb::info::default_concurrency();
        printBanner(args, nThreads);
        const int status = body(args);
        std::ostringstream summary;
        summary << "\nExecutionTime = " << std::fixed << std::setprecision(2) << timer.seconds()
                << " s  Peak memory = " << formatBytes(peakMemoryBytes()) << "\n";
        if (warningCount() > 0) summary << warningCount() << " warning(s), see above\n";
        info() << summary.str() << "\nEnd\n" << std::endl;
        return status;
    }
    catch (const FatalError& e)
    {
        printFatal(e.message(), e.file(), e.line());
    }
    catch (const std::bad_alloc&)
    {
        printFatal("out of memory (peak so far " + formatBytes(peakMemoryBytes()) + ")", "", 0);
    }
    catch (const std::exception& e)
    {
        printFatal(e.what(), "", 0);
    }
    catch (...)
    {
        printFatal("unknown exception", "", 0);
    }
    return 1;
}
} // namespace pm
