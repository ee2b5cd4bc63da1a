// ArgList and runUtility: options, flags, positional arguments, -case, -threads, -help,
// the errors for unknown or incomplete options, and the OpenFOAM-like output.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <filesystem>
#include <stdexcept>

#include "core/ArgList.hpp"
#include "core/Error.hpp"
#include "core/Log.hpp"

using namespace pm;

namespace
{
// argv from a list of words (argv[0] first).
struct Argv
{
    explicit Argv(std::vector<std::string> words) : words_(std::move(words))
    {
        for (std::string& w : words_) pointers_.push_back(w.data());
        pointers_.push_back(nullptr);
    }
    int argc() const { return static_cast<int>(words_.size()); }
    char** argv() { return pointers_.data(); }

private:
    std::vector<std::string> words_;
    std::vector<char*> pointers_;
};

ArgList checkMeshArgs()
{
    ArgList args("checkMesh", "Checks the mesh.");
    args.addFlag("allGeometry", "include the extra geometry checks");
    args.addOption("json", "file", "write every figure to this file");
    args.addOption("tolerance", "value", "a number");
    return args;
}

std::string fatalMessage(ArgList& args, Argv argv)
{
    try
    {
        args.parse(argv.argc(), argv.argv());
    }
    catch (const FatalError& e)
    {
        return e.message();
    }
    return "(no error)";
}
} // namespace

TEST(ArgList, FlagsOptionsAndDefaults)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh", "-allGeometry", "-json", "out.json", "-tolerance", "1e-3"});
    ASSERT_TRUE(args.parse(argv.argc(), argv.argv()));
    EXPECT_TRUE(args.found("allGeometry"));
    EXPECT_TRUE(args.found("-allGeometry"));
    EXPECT_EQ(*args.option("json"), "out.json");
    EXPECT_DOUBLE_EQ(args.optionScalar("tolerance", 0.0), 1e-3);
    EXPECT_DOUBLE_EQ(args.optionScalar("absent", 2.5), 2.5);
    EXPECT_FALSE(args.option("absent").has_value());
    EXPECT_EQ(args.caseDir(), std::filesystem::path("."));
    EXPECT_EQ(args.threads(), 0);
    EXPECT_EQ(args.commandLine(), "checkMesh -allGeometry -json out.json -tolerance 1e-3");
}

TEST(ArgList, CaseAndThreads)
{
    ArgList args = checkMeshArgs();
    const std::string dir = std::filesystem::temp_directory_path().string();
    Argv argv({"checkMesh", "-case", dir, "-threads", "1"});
    ASSERT_TRUE(args.parse(argv.argc(), argv.argv()));
    EXPECT_EQ(args.caseDir(), std::filesystem::path(dir));
    EXPECT_EQ(args.threads(), 1);
}

TEST(ArgList, PositionalArguments)
{
    ArgList args("surfaceConvert", "");
    args.addArgument("input", "surface to read");
    args.addArgument("output", "surface to write");
    Argv argv({"surfaceConvert", "a.stl", "-case", ".", "b.obj"});
    ASSERT_TRUE(args.parse(argv.argc(), argv.argv()));
    EXPECT_EQ(args.arguments(), (std::vector<std::string>{"a.stl", "b.obj"}));
    ArgList few("surfaceConvert", "");
    few.addArgument("input", "");
    few.addArgument("output", "");
    const std::string message = fatalMessage(few, Argv({"surfaceConvert", "a.stl"}));
    EXPECT_NE(message.find("expects 2 argument(s) (<input> <output>), found 1"), std::string::npos)
        << message;
}

TEST(ArgList, Errors)
{
    ArgList args = checkMeshArgs();
    const std::string unknown = fatalMessage(args, Argv({"checkMesh", "-allGeomtry"}));
    EXPECT_NE(unknown.find("unknown option '-allGeomtry'"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("-allGeometry"), std::string::npos); // the valid ones are listed
    EXPECT_NE(unknown.find("-case <dir>"), std::string::npos);
    EXPECT_NE(unknown.find("-threads <N>"), std::string::npos);
    EXPECT_NE(fatalMessage(args, Argv({"checkMesh", "-json"})).find("needs a value <file>"),
              std::string::npos);
    EXPECT_NE(fatalMessage(args, Argv({"checkMesh", "-case", "/no/such/dir"}))
                  .find("case directory '/no/such/dir' does not exist"),
              std::string::npos);
    EXPECT_NE(fatalMessage(args, Argv({"checkMesh", "-threads", "0"})).find("positive"),
              std::string::npos);
    EXPECT_NE(fatalMessage(args, Argv({"checkMesh", "-threads", "two"})).find("integer"),
              std::string::npos);
    EXPECT_NE(fatalMessage(args, Argv({"checkMesh", "stray"})).find("expects 0 argument(s)"),
              std::string::npos);
    Argv bad({"checkMesh", "-tolerance", "abc"});
    ASSERT_TRUE(args.parse(bad.argc(), bad.argv()));
    EXPECT_THROW(args.optionScalar("tolerance", 0.0), FatalError);
}

TEST(ArgList, HelpPrintsUsageAndStops)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh", "-help"});
    testing::internal::CaptureStdout();
    EXPECT_FALSE(args.parse(argv.argc(), argv.argv()));
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_NE(out.find("Usage: checkMesh [OPTIONS]"), std::string::npos) << out;
    EXPECT_NE(out.find("-allGeometry"), std::string::npos);
    EXPECT_NE(out.find("-json <file>"), std::string::npos);
    EXPECT_NE(out.find("Checks the mesh."), std::string::npos);
}

TEST(RunUtility, SuccessPrintsBannerAndEnd)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh", "-threads", "1"});
    std::size_t parallelism = 0;
    testing::internal::CaptureStdout();
    const int status = runUtility(argv.argc(), argv.argv(), args,
                                  [&](const ArgList&)
                                  {
                                      parallelism = tbb::global_control::active_value(
                                          tbb::global_control::max_allowed_parallelism);
                                      info() << "body ran\n";
                                      return 0;
                                  });
    const std::string out = testing::internal::GetCapturedStdout();
    EXPECT_EQ(status, 0);
    EXPECT_EQ(parallelism, 1u);
    EXPECT_NE(out.find("polyMesher 0.1.0"), std::string::npos) << out;
    EXPECT_NE(out.find("Exec     : checkMesh -threads 1"), std::string::npos) << out;
    EXPECT_NE(out.find("nThreads : 1"), std::string::npos) << out;
    EXPECT_LT(out.find("Case     :"), out.find("body ran"));
    EXPECT_NE(out.find("\nEnd\n"), std::string::npos) << out;
    EXPECT_GT(out.find("\nEnd\n"), out.find("body ran"));
}

TEST(RunUtility, BodyStatusIsTheExitCode)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh"});
    testing::internal::CaptureStdout();
    const int status = runUtility(argv.argc(), argv.argv(), args, [](const ArgList&) { return 3; });
    testing::internal::GetCapturedStdout();
    EXPECT_EQ(status, 3);
}

TEST(RunUtility, FatalErrorBecomesFoamFatalErrorBlock)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh"});
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    const int status =
        runUtility(argv.argc(), argv.argv(), args,
                   [](const ArgList&) -> int
                   { fatalIn("system/meshDict", 12, "keyword 'maxCellSize' is missing"); });
    const std::string out = testing::internal::GetCapturedStdout();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 1);
    EXPECT_NE(err.find("--> FOAM FATAL ERROR: \nkeyword 'maxCellSize' is missing\n"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("    From file: system/meshDict\n    line 12\n"), std::string::npos) << err;
    EXPECT_NE(err.find("FOAM exiting"), std::string::npos);
    EXPECT_EQ(out.find("\nEnd\n"), std::string::npos); // no End after a failure
}

TEST(RunUtility, StdExceptionAndBadOptions)
{
    ArgList args = checkMeshArgs();
    Argv argv({"checkMesh"});
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    int status = runUtility(argv.argc(), argv.argv(), args,
                            [](const ArgList&) -> int { throw std::runtime_error("disk full"); });
    testing::internal::GetCapturedStdout();
    std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 1);
    EXPECT_NE(err.find("--> FOAM FATAL ERROR: \ndisk full\n"), std::string::npos) << err;
    EXPECT_EQ(err.find("From file"), std::string::npos);

    Argv wrong({"checkMesh", "-bogus"});
    bool ran = false;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    status = runUtility(wrong.argc(), wrong.argv(), args,
                        [&](const ArgList&)
                        {
                            ran = true;
                            return 0;
                        });
    testing::internal::GetCapturedStdout();
    err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 1);
    EXPECT_FALSE(ran);
    EXPECT_NE(err.find("unknown option '-bogus'"), std::string::npos) << err;

    Argv help({"checkMesh", "-help"});
    testing::internal::CaptureStdout();
    status = runUtility(help.argc(), help.argv(), args,
                        [&](const ArgList&)
                        {
                            ran = true;
                            return 0;
                        });
    testing::internal::GetCapturedStdout();
    EXPECT_EQ(status, 0);
    EXPECT_FALSE(ran);
}

TEST(ArgList, FatalErrorText)
{
    EXPECT_EQ(fatalErrorText("bad", "", 0), "\n--> FOAM FATAL ERROR: \nbad\n\nFOAM exiting\n\n");
    EXPECT_EQ(fatalErrorText("bad", "f", 0),
              "\n--> FOAM FATAL ERROR: \nbad\n\n    From file: f\n\nFOAM exiting\n\n");
}
