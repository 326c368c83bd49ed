#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <new>
#include <opencv2/core/utils/logger.hpp>
#include <functional>
#include <map>

#include "base/allocator.hpp"
#include "base/atomic_file.hpp"
#include "config/config_io.hpp"
#include "base/log.hpp"
#include "param/value.hpp"
#include "capture/source_uri.hpp"
#include "commands.hpp"

namespace parallax::cli {
int fail(const std::string& message) {
    std::cerr << "error: " << message << "\n";
    return kExitFailure;
}

int failUsage(const std::string& message) {
    std::cerr << "error: " << message << "\n";
    return kExitUsage;
}

int loadSettings(const std::string& configPath, const std::vector<std::string>& sets, config::PipelineConfig& out,
                 const config::PipelineConfig& base) {
    config::PipelineConfig cfg = base;
    if (!configPath.empty()) {
        const config::LoadResult loaded = config::loadConfigFile(configPath);
        if (!loaded.config) return fail("config not applied:\n" + loaded.report());
        cfg = *loaded.config;
    }
    std::vector<std::string> notes;
    auto resolved = config::resolveConfig("", sets, notes, cfg);
    if (!resolved) return failUsage(resolved.error());
    for (const auto& n : notes) std::cerr << "note: " << n << "\n";
    out = *resolved;
    return kExitOk;
}

int writeReport(const std::string& path, const std::string& text) {
    if (Status s = writeFileAtomically(path, text); !s) return fail(s.message());
    std::cerr << "wrote " << path << "\n";
    return kExitOk;
}
int checkReportDestination(const std::string& option, const std::string& path) {
    if (path.empty()) return kExitOk;
    if (Status s = checkWritableDestination(path); !s) return fail(option + " " + s.message());
    return kExitOk;
}
}  // namespace parallax::cli

int main(int argc, char** argv) {
    using namespace parallax;
    keepFrameBuffersInHeap();
    // Our errors name the file and the place; OpenCV's own warnings ("[ WARN:0@0.08] global ...") would only stand
    // before them as noise. OPENCV_LOG_LEVEL still brings them back for debugging.
    if (!std::getenv("OPENCV_LOG_LEVEL")) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    log::setSink([](log::Level level, const std::string& m) {
        if (level != log::Level::Debug) std::cerr << log::levelName(level) << ": " << m << "\n";
    });
    CLI::App app{"parallax-cli: the headless Parallax stereo obstacle-detection engine.\n\n" + capture::sourceUriHelp(),
                 "parallax-cli"};
    app.set_version_flag("--version", std::string("parallax-cli ") + PARALLAX_VERSION);
    app.require_subcommand(1);
    std::map<CLI::App*, cli::Handler> handlers;
    auto add = [&](cli::Handler (*registerFn)(CLI::App&)) {
        const std::size_t before = app.get_subcommands({}).size();
        cli::Handler h = registerFn(app);
        handlers[app.get_subcommands({})[before]] = std::move(h);
    };
    add(cli::addRunCommand);
    add(cli::addDevicesCommand);
    add(cli::addCalibrateCommand);
    add(cli::addInfoCommand);
    add(cli::addParamsCommand);
    add(cli::addSampleCommand);
    add(cli::addEvalCommand);
    add(cli::addBenchCommand);
    add(cli::addExportCommand);
    add(cli::addFlyCommand);
    add(cli::addMavlinkCommand);
    add(cli::addScoreCommand);
    add(cli::addTuneCommand);
    add(cli::addSweepCommand);
    // An empty value ("--mavlink ''") never means "off" or "the default": every option that takes a value refuses it.
    std::function<void(CLI::App*)> refuseEmptyValues = [&](CLI::App* command) {
        for (CLI::Option* opt : command->get_options())
            if (opt->get_items_expected_min() > 0)
                opt->check(CLI::Validator([](std::string& v) { return v.empty() ? std::string("an empty value is not accepted") : std::string(); },
                                          "", "NONEMPTY"));
        for (CLI::App* sub : command->get_subcommands({})) refuseEmptyValues(sub);  // e.g. mavlink listen
    };
    for (CLI::App* sub : app.get_subcommands({})) refuseEmptyValues(sub);
    // A mistyped subcommand: CLI11 would say only "A subcommand is required".
    if (argc >= 2 && argv[1][0] != '-') {
        std::vector<std::string> names;
        for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
        if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
            const std::string near = param::nearest(argv[1], names);
            std::cerr << "parallax-cli: unknown subcommand '" << argv[1] << "'" << (near.empty() ? "" : " (did you mean '" + near + "'?)")
                      << "; see parallax-cli --help\n";
            return cli::kExitUsage;
        }
    }
    // A mistyped option: CLI11 would first say that a required one is missing ("--source is required" for
    // `run --sorce sample:`), or list it among "arguments not expected" without a suggestion. Judged against the
    // options of the subcommand named (the deepest: `sweep plan`), and of those above it.
    if (argc >= 2 && argv[1][0] != '-') {
        std::vector<std::string> known = {"--help", "--version"};
        auto collect = [&](const CLI::App* command) {
            for (const CLI::Option* opt : command->get_options())
                for (const std::string& name : opt->get_lnames()) known.push_back("--" + name);
        };
        const CLI::App* command = app.get_subcommand(argv[1]);
        std::string commandName = argv[1];
        collect(command);
        for (int i = 2; i < argc && argv[i][0] != '-'; ++i) {
            const auto nested = command->get_subcommands([&](const CLI::App* sub) { return sub->get_name() == argv[i]; });
            if (nested.empty()) break;
            command = nested.front();
            commandName += std::string(" ") + argv[i];
            collect(command);
        }
        for (int i = 2; i < argc; ++i) {
            const std::string token = argv[i];
            if (token == "--") break;  // what follows is not an option
            if (token.rfind("--", 0) != 0) continue;
            const std::string name = token.substr(0, token.find('='));
            if (std::find(known.begin(), known.end(), name) != known.end()) continue;
            const std::string near = param::nearest(name, known);
            std::cerr << "parallax-cli " << commandName << ": unknown option '" << name << "'"
                      << (near.empty() ? "" : " (did you mean '" + near + "'?)") << "; see parallax-cli " << commandName
                      << " --help\n";
            return cli::kExitUsage;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : cli::kExitUsage;
    }
    for (auto* sub : app.get_subcommands()) {
        if (!handlers.count(sub)) continue;
        try {
            return handlers[sub]();
        } catch (const std::bad_alloc&) {
            // An image or calibration that asks for more memory than there is: an error, never an abort.
            return cli::fail(sub->get_name() + ": out of memory (an input far larger than a camera's?)");
        }
    }
    return cli::kExitUsage;
}
