// libFuzzer target for the dictionary reader: any input must either parse or fail with
// a FatalError, never crash or hang; what parses must survive write() and parse()
// unchanged, and every typed reader must answer or fail cleanly on every entry.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "core/Dictionary.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"

namespace
{
// Two small files the input may #include (they include each other: a loop).
std::filesystem::path includeDir()
{
    static const std::filesystem::path dir = []
    {
        const auto d = std::filesystem::temp_directory_path() /
                       ("pm_fuzz_dictionary_" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        std::ofstream(d / "a") << "fromA 1;\nsubA { x (1 2 3); }\n#include \"b\"\n";
        std::ofstream(d / "b") << "FoamFile { object b; }\nfromB $fromA;\n#include \"a\"\n";
        std::ofstream(d / "c") << "fromC \"c\";\n";
        return d;
    }();
    return dir;
}

template <class F> void tryRead(F f)
{
    try
    {
        f();
    }
    catch (const pm::FatalError&)
    {
    }
}

bool hugeUniformList(const pm::Entry& e)
{
    const auto& t = e.tokens();
    return !t.empty() && t[0].kind == pm::Token::Kind::number && t[0].number > 1e6;
}

void readEverything(const pm::Dictionary& dict)
{
    for (const pm::Entry& e : dict.entries())
    {
        dict.find(e.keyword());
        if (e.isDict())
        {
            readEverything(e.dict());
            continue;
        }
        tryRead([&] { e.toScalar(); });
        tryRead([&] { e.toLabel(); });
        tryRead([&] { e.toBool(); });
        tryRead([&] { e.toWord(); });
        tryRead([&] { e.toVector(); });
        tryRead([&] { e.dict(); });
        if (hugeUniformList(e)) continue;
        tryRead([&] { e.toScalarList(); });
        tryRead([&] { e.toLabelList(); });
        tryRead([&] { e.toWordList(); });
        tryRead([&] { e.toVectorList(); });
    }
    for (const char* key : {"maxCellSize", "inlet", "patch0001", "orifice04", ""})
        tryRead([&] { dict.get<double>(key); });
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    static const bool quiet = []
    {
        pm::setInfoQuiet(true);
        return true;
    }();
    (void)quiet;
    pm::DictionaryParseOptions options;
    options.includeRoot = includeDir();
    options.maxCopiedTokens = 100000;
    const std::string source = (includeDir() / "input").string();
    const std::string_view text(reinterpret_cast<const char*>(data), size);

    pm::Dictionary dict;
    try
    {
        dict = pm::Dictionary::parse(text, source, options);
    }
    catch (const pm::FatalError&)
    {
        return 0;
    }
    readEverything(dict);

    // Round trip: what was written reads back to the same dictionary, and writes the same.
    const std::string written = dict.write();
    pm::Dictionary again;
    try
    {
        again = pm::Dictionary::parse(written, source, options);
    }
    catch (const pm::FatalError& e)
    {
        std::fprintf(stderr, "written text does not parse: %s\n---\n%s---\n", e.what(),
                     written.c_str());
        std::abort();
    }
    if (!(dict == again) || again.write() != written)
    {
        std::fprintf(stderr, "round trip changed the dictionary:\n---\n%s---\n%s---\n",
                     written.c_str(), again.write().c_str());
        std::abort();
    }
    return 0;
}
