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
#include "base/text_file.hpp"

namespace parallax::yaml {

/// "LINE:COLUMN" (1-based) of a node, for messages.
inline std::string where(const YAML::Mark& m) { return std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1); }

/// "NAME:LINE:COLUMN" of a node read from the file NAME; only "NAME" for a node built in memory (no place).
inline std::string placeIn(const std::string& name, const YAML::Mark& m) {
    return m.is_null() ? name : name + ":" + where(m);
}

/// The first duplicate key in any mapping under `node` (or an expansion beyond kMaxYamlNodes): where, and what to say.
struct DuplicateKey {
    YAML::Mark at;
    std::string message;  ///< "key 'k' appears twice (first at L:C)"
};
/// Nodes a document may expand to: aliases make a 500-byte file expand exponentially ("billion laughs"), which
/// every later walk would follow; no Parallax file comes near this.
inline constexpr std::size_t kMaxYamlNodes = 100000;

inline std::optional<DuplicateKey> findDuplicateKey(const YAML::Node& node, std::size_t& visited) {
    if (++visited > kMaxYamlNodes)
        return DuplicateKey{node.Mark(), "the document expands to more than " + std::to_string(kMaxYamlNodes) + " nodes (aliases nested too deep?)"};
    if (node.IsMap()) {
        std::map<std::string, YAML::Mark> seen;
        for (const auto& kv : node) {
            if (kv.first.IsScalar()) {
                const auto [it, inserted] = seen.emplace(kv.first.Scalar(), kv.first.Mark());
                if (!inserted) return DuplicateKey{kv.first.Mark(), "key '" + kv.first.Scalar() + "' appears twice (first at " + where(it->second) + ")"};
            }
            if (auto d = findDuplicateKey(kv.second, visited)) return d;
        }
    } else if (node.IsSequence()) {
        for (const auto& item : node)
            if (auto d = findDuplicateKey(item, visited)) return d;
    }
    return std::nullopt;
}

/// Also refuses documents that expand beyond kMaxYamlNodes.
inline std::optional<DuplicateKey> findDuplicateKey(const YAML::Node& node) {
    std::size_t visited = 0;
    return findDuplicateKey(node, visited);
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

/// A file read as one strict document (readTextFile's checks first); `what` names the kind of file ("clips manifest").
inline Result<YAML::Node> loadSingleDocumentFile(const std::string& path, const std::string& what) {
    auto text = readTextFile(path, what);
    if (!text) return text.status();
    return loadSingleDocument(*text, path);
}

}  // namespace parallax::yaml
