#include "eval/dataset.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/yaml_strict.hpp"

namespace parallax::eval {
namespace fs = std::filesystem;

Result<Dataset> loadDataset(const std::string& path, const std::string& rootOverride) {
    auto loaded = yaml::loadSingleDocumentFile(path, "dataset manifest");
    if (!loaded) return loaded.status();
    const YAML::Node root = *loaded;
    if (!root.IsMap()) return Status::error(path + ": a dataset manifest is a YAML mapping with 'scenes'");
    Dataset ds;
    const fs::path base = fs::path(path).parent_path();
    ds.root = !rootOverride.empty() ? fs::weakly_canonical(fs::path(rootOverride)).string()
                                    : fs::weakly_canonical(base / (root["root"] ? root["root"].as<std::string>() : std::string("."))).string();
    const YAML::Node scenes = root["scenes"];
    if (!scenes || !scenes.IsSequence() || scenes.size() == 0) return Status::error(path + ": needs a non-empty 'scenes' list");
    for (const auto& n : scenes) {
        const auto where = path + ":" + std::to_string(n.Mark().line + 1);
        try {
            Scene s;
            s.name = n["name"].as<std::string>();
            s.group = n["group"] ? n["group"].as<std::string>() : "other";
            auto file = [&](const char* key) { return (fs::path(ds.root) / n[key].as<std::string>()).string(); };
            s.left = file("left");
            s.right = file("right");
            s.groundTruth = file("gt");
            if (n["mask"]) s.mask = file("mask");
            if (n["calibration"]) s.calibration = file("calibration");
            if (n["classes"]) s.classes = file("classes");
            if (!s.classes.empty() && s.calibration.empty()) return Status::error(where + ": classes are scored with a calibration: add 'calibration'");
            s.scale = n["scale"] ? n["scale"].as<double>() : 0.0;
            s.minDisparity = n["min_disparity"] ? n["min_disparity"].as<int>() : 0;
            s.numDisparities = n["num_disparities"].as<int>();
            if (s.numDisparities < 1 || s.numDisparities > 256) return Status::error(where + ": num_disparities must be 1..256");
            ds.scenes.push_back(std::move(s));
        } catch (const YAML::Exception& e) {
            return Status::error(where + ": scene needs name, left, right, gt and num_disparities (" + e.msg + ")");
        }
    }
    return ds;
}

}  // namespace parallax::eval
