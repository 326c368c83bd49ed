#pragma once
/// Spec<T>: everything Parallax knows about one tunable besides its default (which is the member
/// initialiser of the stage's params struct). Stage params structs list their fields in a static
/// describe(visitor) function; the registry (config/registry.hpp) is built from those lists.
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace parallax::param {

/// When a change takes effect in a running engine.
enum class Apply {
    Live,       ///< at the next frame, also while a slider is dragged
    OnRelease,  ///< when the slider is released (costly to rebuild, e.g. LUTs)
};

enum class Type { Int, Double, Bool, Enum };

const char* typeName(Type t);
const char* applyName(Apply a);

/// Type-independent description of a parameter, as shown by tools and the GUI panel.
struct Info {
    std::string key;    ///< dotted snake case, e.g. "sad.window"; the part before the last dot is its group
    std::string label;  ///< short human name for panels
    std::string help;   ///< one-line description (tooltip, docs)
    std::string unit;   ///< "px", "m", "m/s", "" for none
    Type type = Type::Int;
    double min = std::numeric_limits<double>::lowest();
    double max = std::numeric_limits<double>::max();
    double step = 0;                   ///< 0: continuous; for Int at least 1
    bool odd = false;                  ///< Int only: the value must be odd
    std::vector<std::string> choices;  ///< Enum only: the accepted names, in order
    Apply apply = Apply::Live;
    /// The key has an effect only while another key has one of these values (e.g. sad.window while
    /// stereo.algorithm is sad); empty: always. The panel greys a key that does nothing now, saying why.
    struct Condition {
        std::string key;
        std::vector<std::string> values;  ///< as text: enum names, true/false
    };
    std::vector<Condition> appliesWhen;

    std::string group() const { return key.substr(0, key.rfind('.')); }
    std::string name() const { return key.substr(key.rfind('.') + 1); }
    bool hasRange() const { return min != std::numeric_limits<double>::lowest() || max != std::numeric_limits<double>::max(); }
};

template <class T>
struct TypeOf;
template <>
struct TypeOf<int> {
    static constexpr Type value = Type::Int;
};
template <>
struct TypeOf<double> {
    static constexpr Type value = Type::Double;
};
template <>
struct TypeOf<bool> {
    static constexpr Type value = Type::Bool;
};

/// Builder for Info, typed by the field it describes. Enum fields give their choices as
/// name/value pairs so that the registry can map names to enumerators.
template <class T>
class Spec {
public:
    explicit Spec(std::string key) {
        m_info.key = std::move(key);
        if constexpr (std::is_enum_v<T>) {
            m_info.type = Type::Enum;
        } else {
            m_info.type = TypeOf<T>::value;
            if constexpr (std::is_same_v<T, int>) m_info.step = 1;
        }
    }
    Spec& label(std::string s) { m_info.label = std::move(s); return *this; }
    Spec& help(std::string s) { m_info.help = std::move(s); return *this; }
    Spec& unit(std::string s) { m_info.unit = std::move(s); return *this; }
    Spec& range(double lo, double hi) { m_info.min = lo; m_info.max = hi; return *this; }
    Spec& step(double s) { m_info.step = s; return *this; }
    Spec& odd() { m_info.odd = true; m_info.step = 2; return *this; }
    Spec& apply(Apply a) { m_info.apply = a; return *this; }
    Spec& appliesWhen(std::string key, std::vector<std::string> values) {
        m_info.appliesWhen.push_back({std::move(key), std::move(values)});
        return *this;
    }
    Spec& choices(std::vector<std::pair<std::string, T>> c) {
        m_choiceValues.clear();
        m_info.choices.clear();
        for (auto& [name, value] : c) {
            m_info.choices.push_back(name);
            m_choiceValues.push_back(value);
        }
        return *this;
    }

    const Info& info() const { return m_info; }
    const std::vector<T>& choiceValues() const { return m_choiceValues; }

private:
    Info m_info;
    std::vector<T> m_choiceValues;
};

/// Two values of one params section are equal, field by field as its describe() lists them: generated from the
/// registry's declarations, so a new key cannot be forgotten by a hand-written comparison.
template <class Section>
bool sameSection(const Section& a, const Section& b) {
    bool same = true;
    Section::describe([&](auto member, auto&&) { same = same && a.*member == b.*member; });
    return same;
}

}  // namespace parallax::param
