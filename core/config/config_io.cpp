#include "config/config_io.hpp"

#include "base/atomic_file.hpp"
#include "base/text_file.hpp"

#include <yaml-cpp/yaml.h>

#include "config/yaml_strict.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/strings.hpp"
#include "config/registry.hpp"

namespace parallax::config {
namespace {

/// Sections a config file must contain: the stereo section says which matcher runs.
const std::vector<std::string> kRequiredSections = {"stereo"};

class Loader {
public:
    explicit Loader(std::string name) : m_name(std::move(name)) {}

    void issue(const YAML::Mark& mark, std::string message) {
        ConfigIssue i;
        i.file = m_name;
        if (!mark.is_null()) {
            i.line = mark.line + 1;
            i.column = mark.column + 1;
        }
        i.message = std::move(message);
        m_issues.push_back(std::move(i));
    }

    /// For problems that belong to the file as a whole (reported at line 1, column 1).
    void issueAtStart(std::string message) { m_issues.push_back({m_name, 1, 1, std::move(message)}); }

    void walk(const YAML::Node& map, const std::string& prefix) {
        const Registry& reg = Registry::instance();
        for (auto it = map.begin(); it != map.end(); ++it) {
            // Copies, not references: yaml-cpp's iterator hands out a temporary pair on each dereference.
            const YAML::Node keyNode = it->first;
            const YAML::Node value = it->second;
            const std::string name = keyNode.Scalar();
            const std::string key = prefix.empty() ? name : prefix + "." + name;
            if (prefix.empty() && name == "schema_version") continue;
            if (value.IsMap()) {
                if (!isGroupPrefix(key)) {
                    unknown(keyNode.Mark(), key, "section");
                    continue;
                }
                walk(value, key);
                continue;
            }
            const Entry* e = reg.find(key);
            if (!e) {
                if (isGroupPrefix(key)) issue(value.Mark(), "'" + key + "' is a section and must hold a mapping of parameters");
                else unknown(keyNode.Mark(), key, "parameter");
                continue;
            }
            if (!value.IsScalar()) {
                issue(value.Mark(), key + ": expected a single " + std::string(param::typeName(e->info.type)) + " value");
                continue;
            }
            if (value.Tag() == "!" && e->info.type != param::Type::Enum) {  // quoted: "7" is text, not a number
                issue(value.Mark(), key + ": expected " + std::string(param::typeName(e->info.type)) +
                                        ", got the quoted string \"" + value.Scalar() + "\"");
                continue;
            }
            auto parsed = param::parseText(e->info, value.Scalar());
            if (!parsed) {
                issue(value.Mark(), parsed.error());
                continue;
            }
            if (Status s = param::validate(e->info, *parsed); !s) {
                issue(value.Mark(), s.message());
                continue;
            }
            if (std::find(m_seen.begin(), m_seen.end(), key) != m_seen.end()) {
                issue(keyNode.Mark(), key + ": given twice");
                continue;
            }
            m_seen.push_back(key);
            e->set(m_config, *parsed);
        }
    }

    LoadResult finish() {
        inheritKeys(m_config, m_seen);
        if (m_issues.empty()) {
            for (const auto& msg : crossCheck(m_config)) issue(YAML::Mark::null_mark(), msg);
        }
        LoadResult r;
        r.issues = std::move(m_issues);
        if (r.issues.empty()) r.config = m_config;
        return r;
    }

    std::vector<ConfigIssue>& issues() { return m_issues; }

private:
    static bool isGroupPrefix(const std::string& key) {
        for (const auto& g : Registry::instance().groups())
            if (g == key || text::startsWith(g, key + ".")) return true;
        return false;
    }

    void unknown(const YAML::Mark& mark, const std::string& key, const char* what) {
        std::vector<std::string> candidates = Registry::instance().keys();
        if (std::string(what) == "section") candidates = Registry::instance().groups();
        std::string msg = std::string("unknown ") + what + " '" + key + "'";
        const std::string near = param::nearest(key, candidates);
        if (!near.empty()) msg += " (did you mean '" + near + "'?)";
        issue(mark, msg);
    }

    std::string m_name;
    PipelineConfig m_config;
    std::vector<ConfigIssue> m_issues;
    std::vector<std::string> m_seen;
};

}  // namespace

std::string ConfigIssue::text() const {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
    return s + ": " + message;
}

std::string LoadResult::report() const {
    std::string s;
    for (const auto& i : issues) s += (s.empty() ? "" : "\n") + i.text();
    return s;
}

LoadResult loadConfigText(const std::string& yamlText, const std::string& name) {
    Loader loader(name);
    YAML::Node root;
    try {
        std::vector<YAML::Node> documents = YAML::LoadAll(yamlText);
        if (documents.size() > 1) {
            loader.issue(documents[1].Mark(), "a second YAML document; a config file holds exactly one");
            return loader.finish();
        }
        if (!documents.empty()) root = documents.front();
    } catch (const YAML::Exception& e) {
        loader.issue(e.mark, "YAML syntax error: " + e.msg);
        return loader.finish();
    }
    if (const auto duplicate = yaml::findDuplicateKey(root)) {
        loader.issue(duplicate->at, duplicate->message);
        return loader.finish();
    }
    if (!root.IsMap()) {
        loader.issue(root.Mark(), "a config file must be a YAML mapping with schema_version and sections");
        return loader.finish();
    }
    const YAML::Node version = root["schema_version"];
    if (!version) {
        loader.issueAtStart("missing required key 'schema_version' (this version writes " +
                                              std::to_string(kSchemaVersion) + ")");
    } else {
        auto v = param::parseText(param::Info{"schema_version", "", "", "", param::Type::Int}, version.IsScalar() ? version.Scalar() : "");
        if (!v || std::get<long long>(*v) != kSchemaVersion)
            loader.issue(version.Mark(), "schema_version " + (version.IsScalar() ? version.Scalar() : std::string("?")) +
                                             " is not supported (this version reads " + std::to_string(kSchemaVersion) + ")");
    }
    for (const auto& section : kRequiredSections)
        if (!root[section]) loader.issueAtStart("missing required section '" + section + "'");
    loader.walk(root, "");
    return loader.finish();
}

LoadResult loadConfigFile(const std::string& path) {
    auto text = readTextFile(path, "config file");
    if (!text) {
        LoadResult r;
        const std::string prefix = path + ": ";
        const std::string why = text.error().rfind(prefix, 0) == 0 ? text.error().substr(prefix.size()) : text.error();
        r.issues.push_back({path, 0, 0, why.find("no such") == 0 ? "cannot open config file (no such file)" : why});
        return r;
    }
    return loadConfigText(*text, path);
}

std::string configToYaml(const PipelineConfig& config) {
    const Registry& reg = Registry::instance();
    YAML::Emitter out;
    out << YAML::Comment("Parallax pipeline configuration. Keys and ranges: parallax-cli params");
    out << YAML::BeginMap;
    out << YAML::Key << "schema_version" << YAML::Value << kSchemaVersion;
    for (const auto& group : reg.groups()) {
        out << YAML::Key << group << YAML::Value << YAML::BeginMap;
        for (const auto& e : reg.entries()) {
            if (e.info.group() != group) continue;
            out << YAML::Key << e.info.name() << YAML::Value << param::toText(e.get(config));
            std::string comment = e.info.help;
            if (!e.info.unit.empty()) comment = "[" + e.info.unit + "] " + comment;
            out << YAML::Comment(comment);
        }
        out << YAML::EndMap;
    }
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

Status saveConfigFile(const PipelineConfig& config, const std::string& path) {
    if (Status s = writeFileAtomically(path, configToYaml(config)); !s) return Status::error("cannot save config: " + s.message());
    return Status::ok();
}

Result<PipelineConfig> resolveConfig(const std::string& path, const std::vector<std::string>& overrides, std::vector<std::string>& notes,
                                     const PipelineConfig& base) {
    PipelineConfig cfg = base;
    if (!path.empty()) {
        const LoadResult loaded = loadConfigFile(path);
        if (!loaded.config) return Status::error("config not applied:\n" + loaded.report());
        cfg = *loaded.config;
    }
    auto applied = applyOverrides(cfg, overrides);
    if (!applied) return applied.status();
    notes = *applied;
    const auto problems = crossCheck(cfg);
    if (!problems.empty()) {
        std::string all;
        for (const auto& p : problems) all += (all.empty() ? "" : "\n") + p;
        return Status::error(all);
    }
    return cfg;
}

std::vector<std::string> crossCheck(const PipelineConfig& c) {
    std::vector<std::string> problems;
    if (c.sgbm.p1 != 0 && c.sgbm.p2 != 0 && c.sgbm.p2 <= c.sgbm.p1)
        problems.push_back("sgbm.p2 (" + std::to_string(c.sgbm.p2) + ") must be greater than sgbm.p1 (" +
                           std::to_string(c.sgbm.p1) + ")");
    if (c.sgm.p2 <= c.sgm.p1)
        problems.push_back("sgm.p2 (" + std::to_string(c.sgm.p2) + ") must be greater than sgm.p1 (" + std::to_string(c.sgm.p1) + ")");
    if (c.mavlink.minDistanceCm >= c.ground.farthestM * 100)
        problems.push_back("mavlink.min_distance_cm (" + std::to_string(c.mavlink.minDistanceCm) + ") must be below ground.farthest_m (" +
                           text::formatDouble(c.ground.farthestM) + " m): every sector would read as touching");
    if (c.stereo.minDisparity + c.stereo.numDisparities > 384)
        problems.push_back("stereo.min_disparity + stereo.num_disparities must not exceed 384");
    return problems;
}

}  // namespace parallax::config
