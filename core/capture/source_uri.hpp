#pragma once
#include <map>
#include <string>
#include <vector>

#include "base/status.hpp"

namespace parallax::capture {

/// "scheme:body?k=v&k2=v2". The body may hold commas (two paths); options are the part after the
/// last '?' when every item there is key=value, so GStreamer pipelines keep their own syntax.
struct SourceUri {
    std::string scheme;
    std::string body;
    std::map<std::string, std::string> options;

    std::vector<std::string> bodyParts() const;  ///< body split at ','
    std::string text() const;                    ///< scheme:body?key=value&... (options in key order), as parseSourceUri reads it
    std::string option(const std::string& key, const std::string& fallback = {}) const;
    /// Fails when an option is present that is not in `known`, naming it and the accepted ones.
    Status checkOptions(const std::vector<std::string>& known) const;
    /// A numeric option, strictly: the whole text a number within [lo, hi] ("10abc", "inf", "1e999" are errors
    /// naming the option); `fallback` when absent.
    Result<double> number(const std::string& key, double fallback, double lo, double hi) const;
    /// The same for whole numbers.
    Result<int> integer(const std::string& key, int fallback, int lo, int hi) const;
};

Result<SourceUri> parseSourceUri(const std::string& uri);

/// The URI with each relative file path in it taken from `baseDir`: the paths of pair:, seq:, video: and sample:DIR, and
/// the calibration= and timestamps= options of every scheme (a clips manifest's sources are relative to its folder).
/// Devices and GStreamer pipelines are left as they are; a URI that does not parse is returned unchanged (opening it
/// reports the error).
std::string withPathsFrom(const std::string& uri, const std::string& baseDir);
/// The URI with option `key` set to `value` (replacing one given); a URI that does not parse is returned unchanged.
std::string withOption(const std::string& uri, const std::string& key, const std::string& value);

/// The schemes accepted by openSource and pipeline::openAnySource, with one line of help each.
std::string sourceUriHelp();

}  // namespace parallax::capture
