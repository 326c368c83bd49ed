#pragma once
/// YAML config files. Loading is strict and all-or-nothing: every problem is reported with
/// file:line:column, and on any problem no config is returned, so the caller's previous valid
/// config stays in force. Saving writes every registry key, so save-then-load round-trips exactly.
#include <string>
#include <vector>

#include "base/status.hpp"
#include "config/pipeline_config.hpp"

namespace parallax::config {

struct ConfigIssue {
    std::string file;
    int line = 0;    ///< 1-based; 0 when unknown
    int column = 0;  ///< 1-based; 0 when unknown
    std::string message;
    std::string text() const;  ///< "file:line:column: message"
};

struct LoadResult {
    std::optional<PipelineConfig> config;  ///< set only when issues is empty
    std::vector<ConfigIssue> issues;
    std::string report() const;  ///< one issue per line
};

/// Parses YAML text; `name` is used in messages (a path or "<string>").
LoadResult loadConfigText(const std::string& yaml, const std::string& name);
LoadResult loadConfigFile(const std::string& path);

/// YAML text of every parameter, grouped by section, each with a comment giving unit, range and help.
std::string configToYaml(const PipelineConfig& config);
/// Writes atomically (temporary file, then rename), so a failed save never truncates a good file.
Status saveConfigFile(const PipelineConfig& config, const std::string& path);

/// The config a tool runs with: `base`, replaced by the file when a path is given (strict), then the
/// `key=value` overrides (coerced; their notes are returned through `notes`), then the cross-checks.
Result<PipelineConfig> resolveConfig(const std::string& path, const std::vector<std::string>& overrides, std::vector<std::string>& notes,
                                     const PipelineConfig& base = {});

/// Cross-parameter rules the single-field ranges cannot express (e.g. SGBM P2 > P1).
std::vector<std::string> crossCheck(const PipelineConfig& config);

}  // namespace parallax::config
