#pragma once
/// The parameter registry: one entry per PipelineConfig field, built from the stage params'
/// describe() functions. YAML load/save, --set, `parallax-cli params`, the GUI panel and drone
/// export all iterate it. Immutable after construction, so safe to share between threads.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/pipeline_config.hpp"
#include "param/value.hpp"

namespace parallax::config {

struct Entry {
    param::Info info;
    param::Value defaultValue;
    std::function<param::Value(const PipelineConfig&)> get;
    /// Stores a value that already passed validate() or coerce(); no checks here.
    std::function<void(PipelineConfig&, const param::Value&)> set;
};

class Registry {
public:
    static const Registry& instance();

    const std::vector<Entry>& entries() const { return m_entries; }
    const Entry* find(std::string_view key) const;
    std::vector<std::string> keys() const;
    /// Groups in declaration order ("stereo", "bm", ...).
    std::vector<std::string> groups() const;

    /// Strict: validates then stores. The message names the key.
    Status set(PipelineConfig& config, std::string_view key, const param::Value& value) const;
    /// Interactive: coerces to the nearest valid value; returns the coercion note (may be empty).
    Result<std::string> setCoerced(PipelineConfig& config, std::string_view key, const param::Value& value) const;
    /// Parses "key=value" as an interactive set (CLI --set).
    Result<std::string> setFromText(PipelineConfig& config, std::string_view assignment) const;

    /// Why a key does nothing in this configuration ("only with stereo.algorithm sad (now census)"); nullopt when
    /// it applies. From the keys' appliesWhen conditions.
    std::optional<std::string> inactiveReason(const Entry& entry, const PipelineConfig& config) const;
    /// The condition in words for the docs ("with stereo.algorithm sad"); empty when the key always applies.
    static std::string conditionText(const param::Info& info);

    /// Keys whose values differ between a and b.
    std::vector<std::string> differences(const PipelineConfig& a, const PipelineConfig& b) const;

private:
    Registry();
    std::vector<Entry> m_entries;
};

/// A key that a matcher got for itself after configs had been written with the shared one: a config file, or a set
/// of --set assignments, that gives `from` but not `key` sets `key` to the same value, so that what it meant holds.
struct InheritedKey {
    const char* key;
    const char* from;
};
/// sgm.lr_check from refine.lr_check (before 2026-12-24 the semi-global matcher took the local matchers' check).
inline constexpr InheritedKey kInheritedKeys[] = {{"sgm.lr_check", "refine.lr_check"}};
/// Applies kInheritedKeys to `config`, given the keys a file or a set of assignments gave.
void inheritKeys(PipelineConfig& config, const std::vector<std::string>& givenKeys);

/// Applies every "key=value" in order to a copy of `config`; all or nothing.
/// Returns the coercion notes, or every error found.
Result<std::vector<std::string>> applyOverrides(PipelineConfig& config, const std::vector<std::string>& assignments);

}  // namespace parallax::config
