#include "tune/search_space.hpp"

#include <algorithm>
#include <cmath>

#include <yaml-cpp/yaml.h>

#include "config/yaml_strict.hpp"

namespace parallax::tune {
namespace {
Result<SearchSpace> searchSpaceFrom(const YAML::Node& root, const std::string& path);
}  // namespace

param::Value Dimension::valueAt(double u) const {
    u = std::clamp(u, 0.0, 1.0);
    if (!choices.empty()) {
        const auto n = choices.size();
        return choices[std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)))];
    }
    const param::Info& info = entry->info;
    // The ends exactly: exp(log(lo)) can round just outside [lo, hi], a value the registry would refuse.
    const double v = u <= 0 ? lo : u >= 1 ? hi : logScale ? std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo))) : lo + u * (hi - lo);
    if (info.type == param::Type::Int) {
        // Snap to the registry's grid (steps from the range's start, odd values), staying inside [lo, hi].
        double step = std::max(1.0, info.step);
        if (info.odd && std::fmod(step, 2.0) != 0) step *= 2;  // odd values are two apart
        double start = std::ceil(lo);
        if (info.odd && std::llround(start) % 2 == 0) start += 1;
        const double last = start + std::floor((hi - start) / step) * step;  // the last grid value inside [lo, hi]
        return static_cast<long long>(std::llround(std::clamp(start + std::round((v - start) / step) * step, start, std::max(start, last))));
    }
    // A log-scaled range keeps its spacing (a linear step would fold the lowest decade into a value or two; the registry
    // checks no step for doubles); a linear one snaps to the registry's step.
    if (info.step > 0 && !logScale) return std::clamp(lo + std::round((v - lo) / info.step) * info.step, lo, hi);
    return v;
}

double Dimension::unitOf(const param::Value& v) const {
    if (!choices.empty()) {
        const auto it = std::find(choices.begin(), choices.end(), v);
        const double index = it == choices.end() ? 0.0 : static_cast<double>(it - choices.begin());
        return (index + 0.5) / static_cast<double>(choices.size());
    }
    const double x = std::holds_alternative<long long>(v) ? static_cast<double>(std::get<long long>(v))
                     : std::holds_alternative<double>(v)  ? std::get<double>(v)
                                                          : lo;
    if (logScale) return x > 0 ? std::clamp((std::log(x) - std::log(lo)) / (std::log(hi) - std::log(lo)), 0.0, 1.0) : 0.0;
    return hi > lo ? std::clamp((x - lo) / (hi - lo), 0.0, 1.0) : 0.5;
}

Result<config::PipelineConfig> SearchSpace::apply(const config::PipelineConfig& base, const std::vector<param::Value>& values) const {
    config::PipelineConfig c = base;
    std::vector<std::string> keys;
    for (std::size_t i = 0; i < dimensions.size(); ++i) {
        if (Status s = config::Registry::instance().set(c, dimensions[i].key(), values.at(i)); !s) return s;
        keys.push_back(dimensions[i].key());
    }
    config::inheritKeys(c, keys);  // a space over refine.lr_check tunes sgm's check too, as it did before sgm had its own
    return c;
}

std::vector<param::Value> SearchSpace::valuesOf(const config::PipelineConfig& config) const {
    std::vector<param::Value> out;
    for (const auto& d : dimensions) out.push_back(d.entry->get(config));
    return out;
}

std::string SearchSpace::keyList() const {
    std::string keys;
    for (const auto& d : dimensions) keys += (keys.empty() ? "" : " ") + d.key();
    return keys;
}

std::string searchSpaceYaml(const SearchSpace& space) {
    std::string out = "keys:\n";
    char b[64];
    for (const auto& d : space.dimensions) {
        out += "  " + d.key() + ": ";
        if (!d.choices.empty()) {
            std::string list;
            for (const auto& c : d.choices) list += (list.empty() ? "" : ", ") + param::toText(c);
            out += "[" + list + "]\n";
        } else {
            std::snprintf(b, sizeof b, "{min: %.17g, max: %.17g}\n", d.lo, d.hi);
            out += b;
        }
    }
    return out;
}

Result<SearchSpace> loadSearchSpace(const std::string& path) {
    auto root = yaml::loadSingleDocumentFile(path, "search space");
    if (!root) return root.status();
    return searchSpaceFrom(*root, path);
}

Result<SearchSpace> searchSpaceOfKeys(const std::vector<std::string>& keys) {
    YAML::Node root;
    for (const auto& key : keys) root["keys"][key] = YAML::Node(YAML::NodeType::Map);
    return searchSpaceFrom(root, "the chosen keys");
}

namespace {

Result<SearchSpace> searchSpaceFrom(const YAML::Node& root, const std::string& path) {
    const YAML::Node keys = root.IsMap() ? root["keys"] : YAML::Node();
    if (!keys || !keys.IsMap() || keys.size() == 0) return Status::error(path + ": expected a non-empty map `keys:`");
    const config::Registry& registry = config::Registry::instance();
    SearchSpace space;
    for (const auto& kv : keys) {
        if (!kv.first.IsScalar()) return Status::error(yaml::placeIn(path, kv.first.Mark()) + ": a key must be a parameter name");
        const std::string key = kv.first.Scalar();
        const std::string where = yaml::placeIn(path, kv.first.Mark()) + ": " + key;
        const config::Entry* entry = registry.find(key);
        if (!entry) {
            const std::string near = param::nearest(key, registry.keys());
            return Status::error(where + ": no such parameter" + (near.empty() ? "" : " (did you mean " + near + "?)"));
        }
        Dimension d;
        d.entry = entry;
        const param::Info& info = entry->info;
        const YAML::Node spec = kv.second;
        if (spec.IsSequence()) {
            if (spec.size() == 0) return Status::error(where + ": an empty list of values");
            for (const auto& item : spec) {
                if (!item.IsScalar())
                    return Status::error(yaml::placeIn(path, item.Mark()) + ": " + key + ": a value must be a number or a name");
                auto v = param::parseText(info, item.Scalar());
                if (!v) return Status::error(where + ": " + v.error());
                if (Status s = param::validate(info, *v); !s) return Status::error(where + ": " + s.message());
                d.choices.push_back(*v);
            }
        } else if (spec.IsMap() || spec.IsNull()) {
            for (const auto& field : spec)
                if (const auto name = field.first.IsScalar() ? field.first.Scalar() : std::string("(not a name)");
                    name != "min" && name != "max")
                    return Status::error(where + ": unknown field `" + name + "` (min, max, or a list of values)");
            if (info.type == param::Type::Enum) {
                for (const auto& c : info.choices) d.choices.emplace_back(c);
            } else if (info.type == param::Type::Bool) {
                d.choices = {param::Value(false), param::Value(true)};
            } else {
                if (!info.hasRange() && !(spec["min"] && spec["max"])) return Status::error(where + ": has no range in the registry: give min and max");
                try {
                    d.lo = spec["min"] ? spec["min"].as<double>() : info.min;
                    d.hi = spec["max"] ? spec["max"].as<double>() : info.max;
                } catch (const YAML::Exception& e) {
                    return Status::error(where + ": min and max must be numbers (" + e.what() + ")");
                }
                if (!(d.lo < d.hi)) return Status::error(where + ": min must be below max");
                d.logScale = info.type == param::Type::Double && d.lo > 0 && d.hi >= 100 * d.lo;
                if (d.lo < info.min || d.hi > info.max)
                    return Status::error(where + ": [" + std::to_string(d.lo) + ", " + std::to_string(d.hi) + "] leaves the registry's range [" +
                                         std::to_string(info.min) + ", " + std::to_string(info.max) + "]");
            }
        } else {
            return Status::error(where + ": expected {}, {min, max} or a list of values");
        }
        space.dimensions.push_back(std::move(d));
    }
    return space;
}

}  // namespace

}  // namespace parallax::tune
