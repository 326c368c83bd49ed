#include "capture/source_uri.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "base/strings.hpp"

namespace parallax::capture {

std::vector<std::string> SourceUri::bodyParts() const { return text::split(body, ','); }

std::string SourceUri::text() const {
    std::string query;
    for (const auto& [key, value] : options) query += (query.empty() ? "?" : "&") + key + "=" + value;
    return scheme + ":" + body + query;
}

std::string SourceUri::option(const std::string& key, const std::string& fallback) const {
    const auto it = options.find(key);
    return it == options.end() ? fallback : it->second;
}

Status SourceUri::checkOptions(const std::vector<std::string>& known) const {
    for (const auto& [k, v] : options) {
        if (std::find(known.begin(), known.end(), k) != known.end()) continue;
        std::string list;
        for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
        return Status::error(scheme + ": unknown option '" + k + "' (accepted: " + list + ")");
    }
    return Status::ok();
}

Result<double> SourceUri::number(const std::string& key, double fallback, double lo, double hi) const {
    const auto it = options.find(key);
    if (it == options.end()) return fallback;
    const std::string& t = it->second;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !(v >= lo && v <= hi))
        return Status::error(scheme + ": option " + key + "='" + t + "' is not a number in " + text::formatDouble(lo) + " .. " + text::formatDouble(hi));
    return v;
}

Result<int> SourceUri::integer(const std::string& key, int fallback, int lo, int hi) const {
    const auto it = options.find(key);
    if (it == options.end()) return fallback;
    int v = 0;
    if (!text::parseInt(it->second, v) || v < lo || v > hi)
        return Status::error(scheme + ": option " + key + "='" + it->second + "' is not a whole number in " + std::to_string(lo) + " .. " +
                             std::to_string(hi));
    return v;
}

Result<SourceUri> parseSourceUri(const std::string& uri) {
    const auto colon = uri.find(':');
    if (colon == std::string::npos || colon == 0)
        return Status::error("source '" + uri + "' has no scheme; expected e.g. pair:, seq:, video:, v4l2:, gst:, sample:\n" +
                             sourceUriHelp());
    SourceUri u;
    u.scheme = uri.substr(0, colon);
    std::string rest = uri.substr(colon + 1);
    const auto q = rest.rfind('?');
    if (q != std::string::npos) {
        std::map<std::string, std::string> opts;
        bool allPairs = true;
        std::string problem;
        for (const auto& item : text::split(std::string_view(rest).substr(q + 1), '&')) {
            const auto eq = item.find('=');
            if (eq == std::string::npos || eq == 0) {
                allPairs = false;
                break;
            }
            const std::string key = item.substr(0, eq);
            if (problem.empty() && opts.count(key)) problem = "option '" + key + "' is given twice";
            if (problem.empty() && eq + 1 == item.size()) problem = "option '" + key + "' has no value";
            opts[key] = item.substr(eq + 1);
        }
        if (allPairs && !problem.empty()) return Status::error("source '" + uri + "': " + problem);
        if (allPairs) {
            u.options = std::move(opts);
            rest = rest.substr(0, q);
        }
    }
    u.body = rest;
    return u;
}

std::string withPathsFrom(const std::string& uri, const std::string& baseDir) {
    auto parsed = parseSourceUri(uri);
    if (!parsed) return uri;
    auto resolve = [&](const std::string& p) {
        return p.empty() || std::filesystem::path(p).is_absolute() ? p : (std::filesystem::path(baseDir) / p).lexically_normal().string();
    };
    const std::string& scheme = parsed->scheme;
    if (scheme == "pair" || scheme == "seq" || scheme == "video" || scheme == "sample") {
        std::string body;
        for (const auto& part : parsed->bodyParts()) body += (body.empty() ? "" : ",") + resolve(part);
        parsed->body = body;
    }
    for (auto& [key, value] : parsed->options)
        if (key == "calibration" || key == "timestamps" || key == "self_mask") value = resolve(value);
    return parsed->text();
}

std::string withOption(const std::string& uri, const std::string& key, const std::string& value) {
    auto parsed = parseSourceUri(uri);
    if (!parsed) return uri;
    parsed->options[key] = value;
    return parsed->text();
}

std::string sourceUriHelp() {
    return "Source URIs:\n"
           "  pair:LEFT,RIGHT                    two image files (one frame)\n"
           "  seq:LEFTDIR,RIGHTDIR               two folders of images, sorted naturally (?fps=N, default 10;\n"
           "                                     &timestamps=FILE: frame times from a frame,time_s CSV, or\n"
           "                                     EuRoC's camN/data.csv)\n"
           "  seq:LEFTGLOB,RIGHTGLOB             two glob patterns, e.g. seq:l/*.png,r/*.png\n"
           "  video:PATH?layout=sbs|tb           one video file with side-by-side or top-bottom views\n"
           "  video:LEFT,RIGHT                   two video files\n"
           "  v4l2:/dev/videoN?layout=sbs|y16    one camera: side-by-side, or Tara-style interleaved Y16\n"
           "                                     (&width=W&height=H&fps=F&format=GREY|Y16|YUYV|MJPG&swap=1)\n"
           "  v4l2:/dev/videoA,/dev/videoB       two cameras paired by timestamp\n"
           "  gst:PIPELINE                       GStreamer pipeline ending in appsink (?layout=sbs|tb)\n"
           "  sample:                            the bundled synthetic clip (generated on first use)\n"
           "  sample:DIR                         a clip made by 'parallax-cli sample --out DIR'\n"
           "  Every source takes ?calibration=FILE and ?self_mask=FILE (the vehicle's own parts in view).";
}

}  // namespace parallax::capture
