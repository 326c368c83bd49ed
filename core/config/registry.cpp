#include "config/registry.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <variant>

#include "base/strings.hpp"

namespace parallax::config {
namespace {

template <class Section, class T>
Entry makeEntry(Section PipelineConfig::*section, T Section::*field, const param::Spec<T>& spec) {
    Entry e;
    e.info = spec.info();
    if constexpr (std::is_enum_v<T>) {
        const std::vector<T> values = spec.choiceValues();
        const std::vector<std::string> names = e.info.choices;
        e.get = [=](const PipelineConfig& c) -> param::Value {
            const T v = (c.*section).*field;
            for (std::size_t i = 0; i < values.size(); ++i)
                if (values[i] == v) return names[i];
            return std::string("?");
        };
        e.set = [=](PipelineConfig& c, const param::Value& v) {
            const auto& name = std::get<std::string>(v);
            for (std::size_t i = 0; i < names.size(); ++i)
                if (names[i] == name) (c.*section).*field = values[i];
        };
    } else if constexpr (std::is_same_v<T, int>) {
        e.get = [=](const PipelineConfig& c) -> param::Value { return static_cast<long long>((c.*section).*field); };
        e.set = [=](PipelineConfig& c, const param::Value& v) { (c.*section).*field = static_cast<int>(std::get<long long>(v)); };
    } else if constexpr (std::is_same_v<T, double>) {
        e.get = [=](const PipelineConfig& c) -> param::Value { return (c.*section).*field; };
        e.set = [=](PipelineConfig& c, const param::Value& v) {
            if (const auto* i = std::get_if<long long>(&v)) (c.*section).*field = static_cast<double>(*i);
            else (c.*section).*field = std::get<double>(v);
        };
    } else {
        static_assert(std::is_same_v<T, bool>, "unsupported parameter type");
        e.get = [=](const PipelineConfig& c) -> param::Value { return (c.*section).*field; };
        e.set = [=](PipelineConfig& c, const param::Value& v) { (c.*section).*field = std::get<bool>(v); };
    }
    e.defaultValue = e.get(PipelineConfig{});
    return e;
}

}  // namespace

Registry::Registry() {
    PipelineConfig::forEachSection([this](auto section) {
        using Section = typename std::remove_reference_t<decltype(PipelineConfig{}.*section)>;
        Section::describe([&](auto field, const auto& spec) { m_entries.push_back(makeEntry(section, field, spec)); });
    });
}

const Registry& Registry::instance() {
    static const Registry registry;
    return registry;
}

const Entry* Registry::find(std::string_view key) const {
    for (const auto& e : m_entries)
        if (e.info.key == key) return &e;
    return nullptr;
}

std::vector<std::string> Registry::keys() const {
    std::vector<std::string> k;
    for (const auto& e : m_entries) k.push_back(e.info.key);
    return k;
}

std::vector<std::string> Registry::groups() const {
    std::vector<std::string> g;
    for (const auto& e : m_entries)
        if (std::find(g.begin(), g.end(), e.info.group()) == g.end()) g.push_back(e.info.group());
    return g;
}

namespace {
Status unknownKey(std::string_view key, const std::vector<std::string>& keys) {
    std::string msg = "unknown parameter '" + std::string(key) + "'";
    const std::string near = param::nearest(key, keys);
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    return Status::error(msg);
}
}  // namespace

Status Registry::set(PipelineConfig& config, std::string_view key, const param::Value& value) const {
    const Entry* e = find(key);
    if (!e) return unknownKey(key, keys());
    if (Status s = param::validate(e->info, value); !s) return s;
    e->set(config, value);
    return Status::ok();
}

Result<std::string> Registry::setCoerced(PipelineConfig& config, std::string_view key, const param::Value& value) const {
    const Entry* e = find(key);
    if (!e) return unknownKey(key, keys());
    // The default is always accepted as it is, also where it lies off the step's grid (guided.epsilon's 0.001 on the
    // grid 1e-5 + k 1e-4 would become 0.00101; fuzzy.a2_fraction's 2/3 on a 0.05 grid): setting a key to its default
    // must give the default.
    if (e->info.type == param::Type::Double && std::holds_alternative<double>(value) &&
        std::holds_alternative<double>(e->defaultValue)) {
        const double v = std::get<double>(value), d = std::get<double>(e->defaultValue);
        if (std::abs(v - d) <= 1e-12 * std::max(1.0, std::abs(d))) {
            e->set(config, e->defaultValue);
            return std::string();
        }
    }
    auto coerced = param::coerce(e->info, value);
    if (!coerced) return coerced.status();
    e->set(config, coerced->value);
    return coerced->note;
}

Result<std::string> Registry::setFromText(PipelineConfig& config, std::string_view assignment) const {
    const auto eq = assignment.find('=');
    if (eq == std::string_view::npos)
        return Status::error("'" + std::string(assignment) + "' is not of the form key=value");
    const std::string key = text::trim(assignment.substr(0, eq));
    const Entry* e = find(key);
    if (!e) return unknownKey(key, keys());
    auto value = param::parseText(e->info, assignment.substr(eq + 1));
    if (!value) return value.status();
    return setCoerced(config, key, *value);
}

std::string Registry::conditionText(const param::Info& info) {
    std::string text;
    for (const auto& c : info.appliesWhen) {
        std::string values;
        for (const auto& v : c.values) values += (values.empty() ? "" : " or ") + v;
        text += (text.empty() ? "with " : " and ") + c.key + " " + values;
    }
    return text;
}

std::optional<std::string> Registry::inactiveReason(const Entry& entry, const PipelineConfig& config) const {
    for (const auto& c : entry.info.appliesWhen) {
        const Entry* other = find(c.key);
        if (!other) continue;  // a test holds that every condition names a key
        const std::string now = param::toText(other->get(config));
        if (std::find(c.values.begin(), c.values.end(), now) == c.values.end()) return "only " + conditionText(entry.info) + " (now " + c.key + " " + now + ")";
    }
    return std::nullopt;
}

std::vector<std::string> Registry::differences(const PipelineConfig& a, const PipelineConfig& b) const {
    std::vector<std::string> d;
    for (const auto& e : m_entries)
        if (e.get(a) != e.get(b)) d.push_back(e.info.key);
    return d;
}

void inheritKeys(PipelineConfig& config, const std::vector<std::string>& givenKeys) {
    const Registry& reg = Registry::instance();
    auto given = [&](const char* key) { return std::find(givenKeys.begin(), givenKeys.end(), key) != givenKeys.end(); };
    for (const InheritedKey& k : kInheritedKeys) {
        if (!given(k.from) || given(k.key)) continue;
        const Entry* from = reg.find(k.from);
        const Entry* to = reg.find(k.key);
        if (from && to) to->set(config, from->get(config));  // same type and range (the tests hold it)
    }
}

Result<std::vector<std::string>> applyOverrides(PipelineConfig& config, const std::vector<std::string>& assignments) {
    PipelineConfig candidate = config;
    std::vector<std::string> notes, keys;
    std::string errors;
    for (const auto& a : assignments) {
        auto r = Registry::instance().setFromText(candidate, a);
        if (!r) errors += (errors.empty() ? "" : "\n") + ("--set " + a + ": " + r.error());
        else if (!r->empty()) notes.push_back(*r);
        keys.push_back(text::trim(a.substr(0, a.find('='))));
    }
    if (!errors.empty()) return Status::error(errors);
    inheritKeys(candidate, keys);
    config = candidate;
    return notes;
}

}  // namespace parallax::config
