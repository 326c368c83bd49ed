#pragma once
/// The keys a tuner may change and over what: a YAML file that names registry keys, each with the registry's whole
/// range (`{}`), a narrower one (`{min, max}`) or a list of values; types, steps, odd-only and enum names come from
/// the registry, so nothing is restated:
///   keys:
///     census.window: {min: 5, max: 11}
///     guided.epsilon: {}
///     stereo.algorithm: [census, sad]
#include <string>
#include <vector>

#include "base/status.hpp"
#include "config/registry.hpp"

namespace parallax::tune {

struct Dimension {
    const config::Entry* entry = nullptr;
    double lo = 0, hi = 0;                 ///< numeric keys without a value list
    bool logScale = false;                 ///< a positive Double range over two decades or more is searched in log space
    std::vector<param::Value> choices;     ///< a value list, an enum's names or a bool's two values
    const std::string& key() const { return entry->info.key; }

    /// The value at u in [0, 1]: evenly over the choices, or lo..hi (log-spaced when logScale) snapped to the registry's
    /// step and odd-only.
    param::Value valueAt(double u) const;
    /// Where a value lies, the inverse of valueAt (the middle of a choice's cell); clamped to [0, 1].
    double unitOf(const param::Value& v) const;
};

struct SearchSpace {
    std::vector<Dimension> dimensions;
    /// The config with each dimension set to its value.
    Result<config::PipelineConfig> apply(const config::PipelineConfig& base, const std::vector<param::Value>& values) const;
    std::vector<param::Value> valuesOf(const config::PipelineConfig& config) const;
    /// The keys, space-separated ("census.window stereo.algorithm").
    std::string keyList() const;
};

/// Errors name the file and the key: an unknown key (with the nearest known one), a range outside the registry's or
/// empty, a value the key does not accept, a key without a range and no list.
Result<SearchSpace> loadSearchSpace(const std::string& path);
/// Each key over the registry's whole range (values of enums and bools), as `key: {}` in a file (the desk's Tune dock).
Result<SearchSpace> searchSpaceOfKeys(const std::vector<std::string>& keys);

/// The space as a file loadSearchSpace reads back to the same dimensions, every range and list written out (so a
/// sweep plan means the same under a build whose registry ranges have moved).
std::string searchSpaceYaml(const SearchSpace& space);

}  // namespace parallax::tune
