#pragma once
/// parallax-cli subcommands: each file registers one subcommand and its handler.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "config/pipeline_config.hpp"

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
Handler addMavlinkCommand(CLI::App& app);
Handler addScoreCommand(CLI::App& app);
Handler addTuneCommand(CLI::App& app);
Handler addSweepCommand(CLI::App& app);

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< runtime error: bad file, device, config
inline constexpr int kExitUsage = 2;    ///< bad arguments

/// "error: <message>" on stderr; returns kExitFailure.
int fail(const std::string& message);
/// "error: <message>" on stderr; returns kExitUsage (a bad argument or value on the command line).
int failUsage(const std::string& message);

/// The settings of one command: the --config file (a bad file: exit 1) with the --set overrides on top (a
/// malformed or invalid value: exit 2), cross-checked (a contradiction between values: exit 2); the overrides'
/// coercion notes go to stderr. Returns kExitOk with `out` set, or the exit code after printing the error.
int loadSettings(const std::string& configPath, const std::vector<std::string>& sets, config::PipelineConfig& out,
                 const config::PipelineConfig& base = {});

/// Writes a report (--json, --csv, --markdown) atomically and says so on stderr; a failed write is an error
/// (exit 1) that names the file, never a "wrote" with nothing written.
int writeReport(const std::string& path, const std::string& text);
/// Before the work a report waits for: `path` (given with `option`) is not a folder and its folder exists and is
/// writable, so that a mistyped --json fails in a second, not after a long eval. Empty paths pass. kExitOk, or 1.
int checkReportDestination(const std::string& option, const std::string& path);

}  // namespace parallax::cli
