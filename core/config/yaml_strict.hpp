#pragma once
/// Strict YAML for every file Parallax reads (configs, calibrations, manifests): yaml-cpp takes the first of
/// several documents and one of two equal keys without a word, so a file that says `num_disparities: 64`
/// twice, or holds a second document after `---`, would load as something its author did not write.
/// Header-only: included by the translation units that link yaml-cpp.
#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <vector>
#include <string>

#include "base/status.hpp"

namespace parallax::yaml {

/// "LINE:COLUMN" (1-based) of a node, for messages.
inline std::string where(const YAML::Mark& m) { return std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1); }

/// The first duplicate key in any mapping under `node`: where its second occurrence is, and what to say.
struct DuplicateKey {
    YAML::Mark at;
    std::string message;  ///< "key 'k' appears twice (first at L:C)"
};
inline std::optional<DuplicateKey> findDuplicateKey(const YAML::Node& node) {
    if (node.IsMap()) {
        std::map<std::string, YAML::Mark> seen;
        for (const auto& kv : node) {
            if (kv.first.IsScalar()) {
                const auto [it, inserted] = seen.emplace(kv.first.Scalar(), kv.first.Mark());
                if (!inserted) return DuplicateKey{kv.first.Mark(), "key '" + kv.first.Scalar() + "' appears twice (first at " + where(it->second) + ")"};
            }
            if (auto d = findDuplicateKey(kv.second)) return d;
        }
    } else if (node.IsSequence()) {
        for (const auto& item : node)
            if (auto d = findDuplicateKey(item)) return d;
    }
    return std::nullopt;
}

/// Parses exactly one document without duplicate keys; errors name `name` and the place.
inline Result<YAML::Node> loadSingleDocument(const std::string& text, const std::string& name) {
    std::vector<YAML::Node> documents;
    try {
        documents = YAML::LoadAll(text);
    } catch (const YAML::Exception& e) {
        return Status::error(name + ":" + where(e.mark) + ": YAML syntax error: " + e.msg);
    }
    if (documents.size() > 1)
        return Status::error(name + ":" + where(documents[1].Mark()) + ": a second YAML document; the file must hold exactly one");
    const YAML::Node root = documents.empty() ? YAML::Node() : documents.front();
    if (const auto d = findDuplicateKey(root)) return Status::error(name + ":" + where(d->at) + ": " + d->message);
    return root;
}

}  // namespace parallax::yaml
