#pragma once
/// parallax-cli subcommands: each file registers one subcommand and its handler.
#include <CLI/CLI.hpp>
#include <functional>

namespace parallax::cli {

/// The handler runs after parsing; it returns the process exit code.
using Handler = std::function<int()>;

Handler addRunCommand(CLI::App& app);
Handler addDevicesCommand(CLI::App& app);
Handler addCalibrateCommand(CLI::App& app);
Handler addInfoCommand(CLI::App& app);
Handler addParamsCommand(CLI::App& app);
Handler addSampleCommand(CLI::App& app);
Handler addEvalCommand(CLI::App& app);
Handler addBenchCommand(CLI::App& app);
Handler addExportCommand(CLI::App& app);
Handler addFlyCommand(CLI::App& app);

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< runtime error: bad file, device, config
inline constexpr int kExitUsage = 2;    ///< bad arguments

/// "error: <message>" on stderr; returns kExitFailure.
int fail(const std::string& message);

}  // namespace parallax::cli
