#include <iostream>
#include <map>

#include "base/allocator.hpp"
#include "base/log.hpp"
#include "capture/source_uri.hpp"
#include "commands.hpp"

namespace parallax::cli {
int fail(const std::string& message) {
    std::cerr << "error: " << message << "\n";
    return kExitFailure;
}
}  // namespace parallax::cli

int main(int argc, char** argv) {
    using namespace parallax;
    keepFrameBuffersInHeap();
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
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : cli::kExitUsage;
    }
    for (auto* sub : app.get_subcommands())
        if (handlers.count(sub)) return handlers[sub]();
    return cli::kExitUsage;
}
