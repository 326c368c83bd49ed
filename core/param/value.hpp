#pragma once
/// Parameter values in type-erased form, and the two doors a value comes through:
/// strict validation (config files) and coercion to the nearest valid value (sliders, --set).
#include <string>
#include <string_view>
#include <variant>

#include "base/status.hpp"
#include "param/spec.hpp"

namespace parallax::param {

/// Int params hold long long, Double double, Bool bool, Enum the choice name.
using Value = std::variant<long long, double, bool, std::string>;

std::string toText(const Value& v);

/// Parses text as the param's type (no range check). "3.5" is not an Int; Enum must be a choice.
Result<Value> parseText(const Info& info, std::string_view text);

/// Strict check: type, range, oddness, step, choice. The message names the key and the violation.
Status validate(const Info& info, const Value& v);

struct Coerced {
    Value value;
    std::string note;  ///< non-empty when the value was changed, says how and why
};
/// Interactive door: clamps to the range, snaps to the step and to odd values.
/// Fails only for values of the wrong kind (e.g. text for an Int).
Result<Coerced> coerce(const Info& info, const Value& v);

/// Levenshtein-nearest candidate; empty when nothing is close.
std::string nearest(std::string_view key, const std::vector<std::string>& candidates);

}  // namespace parallax::param
