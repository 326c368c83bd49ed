#include "param/value.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "base/strings.hpp"

namespace parallax::param {

const char* typeName(Type t) {
    switch (t) {
        case Type::Int: return "int";
        case Type::Double: return "float";
        case Type::Bool: return "bool";
        case Type::Enum: return "enum";
    }
    return "?";
}

const char* applyName(Apply a) {
    switch (a) {
        case Apply::Live: return "live";
        case Apply::OnRelease: return "on-release";
    }
    return "?";
}

std::string toText(const Value& v) {
    struct Visitor {
        std::string operator()(long long i) const { return std::to_string(i); }
        std::string operator()(double d) const { return text::formatDouble(d); }
        std::string operator()(bool b) const { return b ? "true" : "false"; }
        std::string operator()(const std::string& s) const { return s; }
    };
    return std::visit(Visitor{}, v);
}

namespace {

std::string rangeText(const Info& info) {
    if (info.type == Type::Int) {
        return "[" + std::to_string(static_cast<long long>(info.min)) + ", " +
               std::to_string(static_cast<long long>(info.max)) + "]";
    }
    return "[" + text::formatDouble(info.min) + ", " + text::formatDouble(info.max) + "]";
}

std::string choicesText(const Info& info) {
    std::string s;
    for (const auto& c : info.choices) s += (s.empty() ? "" : ", ") + c;
    return s;
}

bool parseLong(std::string_view t, long long& out) {
    const auto res = std::from_chars(t.data(), t.data() + t.size(), out);
    return res.ec == std::errc() && res.ptr == t.data() + t.size();
}

bool parseDouble(std::string_view t, double& out) {
    if (t == ".inf" || t == "inf") { out = HUGE_VAL; return true; }
    if (t == "-.inf" || t == "-inf") { out = -HUGE_VAL; return true; }
    const auto res = std::from_chars(t.data(), t.data() + t.size(), out);
    return res.ec == std::errc() && res.ptr == t.data() + t.size();
}

}  // namespace

Result<Value> parseText(const Info& info, std::string_view raw) {
    const std::string t = text::trim(raw);
    switch (info.type) {
        case Type::Int: {
            long long i = 0;
            if (parseLong(t, i)) return Value{i};
            double d = 0;
            if (parseDouble(t, d) && std::isfinite(d))
                return Status::error(info.key + ": expected an integer, got '" + t + "' (a fractional number)");
            return Status::error(info.key + ": expected an integer, got '" + t + "'");
        }
        case Type::Double: {
            double d = 0;
            if (parseDouble(t, d) && !std::isnan(d)) return Value{d};
            return Status::error(info.key + ": expected a number, got '" + t + "'");
        }
        case Type::Bool: {
            std::string l = t;
            std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
            if (l == "true" || l == "on" || l == "yes" || l == "1") return Value{true};
            if (l == "false" || l == "off" || l == "no" || l == "0") return Value{false};
            return Status::error(info.key + ": expected true or false, got '" + t + "'");
        }
        case Type::Enum: {
            if (std::find(info.choices.begin(), info.choices.end(), t) != info.choices.end()) return Value{t};
            std::string msg = info.key + ": '" + t + "' is not one of " + choicesText(info);
            const std::string near = nearest(t, info.choices);
            if (!near.empty()) msg += " (did you mean '" + near + "'?)";
            return Status::error(msg);
        }
    }
    return Status::error(info.key + ": unknown parameter type");
}

namespace {
bool kindMatches(const Info& info, const Value& v) {
    switch (info.type) {
        case Type::Int: return std::holds_alternative<long long>(v);
        case Type::Double: return std::holds_alternative<double>(v) || std::holds_alternative<long long>(v);
        case Type::Bool: return std::holds_alternative<bool>(v);
        case Type::Enum: return std::holds_alternative<std::string>(v);
    }
    return false;
}
double asDouble(const Value& v) {
    if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
    return std::get<double>(v);
}
}  // namespace

Status validate(const Info& info, const Value& v) {
    if (!kindMatches(info, v))
        return Status::error(info.key + ": expected " + typeName(info.type) + ", got '" + toText(v) + "'");
    if (info.type == Type::Enum) {
        const auto& s = std::get<std::string>(v);
        if (std::find(info.choices.begin(), info.choices.end(), s) == info.choices.end())
            return Status::error(info.key + ": '" + s + "' is not one of " + choicesText(info));
        return Status::ok();
    }
    if (info.type == Type::Bool) return Status::ok();
    const double d = asDouble(v);
    if (!std::isfinite(d) && info.hasRange())
        return Status::error(info.key + ": " + toText(v) + " is out of range " + rangeText(info));
    if (d < info.min || d > info.max)
        return Status::error(info.key + ": " + toText(v) + " is out of range " + rangeText(info) +
                             (info.unit.empty() ? "" : " " + info.unit));
    if (info.type == Type::Int) {
        const long long i = std::get<long long>(v);
        if (info.odd && i % 2 == 0) return Status::error(info.key + ": " + std::to_string(i) + " must be odd");
        const long long step = static_cast<long long>(info.step);
        if (!info.odd && step > 1 && (i - static_cast<long long>(info.min)) % step != 0)
            return Status::error(info.key + ": " + std::to_string(i) + " is not a multiple of the step " +
                                 std::to_string(step) + " from " + std::to_string(static_cast<long long>(info.min)));
    }
    return Status::ok();
}

Result<Coerced> coerce(const Info& info, const Value& in) {
    if (!kindMatches(info, in))
        return Status::error(info.key + ": expected " + typeName(info.type) + ", got '" + toText(in) + "'");
    if (info.type == Type::Bool) return Coerced{in, {}};
    if (info.type == Type::Enum) {
        if (Status s = validate(info, in); !s) return s;
        return Coerced{in, {}};
    }
    if (info.type == Type::Double) {
        double d = asDouble(in);
        const double original = d;
        d = std::clamp(d, info.min, info.max);
        if (info.step > 0 && info.min != std::numeric_limits<double>::lowest()) {
            // The grid's value as a plain number: 0.6 on a 0.05 grid computes as 12 x 0.05 = 0.6000000000000001,
            // which a slider would send and a saved config would keep. Rounded to three decimals finer than the step
            // (dividing by an exact power of ten rounds once: 60000 / 1e5 is 0.6), also near 0 (-0.3 + 3 x 0.1).
            const double snapped = std::clamp(info.min + std::round((d - info.min) / info.step) * info.step, info.min, info.max);
            const double scale = std::max(1.0, std::pow(10.0, 3 - std::floor(std::log10(info.step))));
            if (std::isfinite(scale) && std::abs(snapped * scale) < 1e15)
                d = std::clamp(std::round(snapped * scale) / scale, info.min, info.max);
            else
                d = snapped;
        }
        Coerced out{Value{d}, {}};
        // A value already on the grid (up to that rounding) is no change worth a note.
        if (!(std::abs(d - original) <= 1e-9 * std::max(info.step, std::abs(original))))
            out.note = info.key + ": " + text::formatDouble(original) + " became " + text::formatDouble(d) +
                       " (range " + rangeText(info) + (info.step > 0 ? ", step " + text::formatDouble(info.step) : "") + ")";
        return out;
    }
    // Int
    const long long original = std::get<long long>(in);
    const long long lo = static_cast<long long>(std::ceil(info.min));
    const long long hi = static_cast<long long>(std::floor(info.max));
    long long i = std::clamp(original, lo, hi);
    std::string why;
    if (i != original) why = "range " + rangeText(info);
    if (info.odd) {
        if (i % 2 == 0) {
            i = (i + 1 <= hi) ? i + 1 : i - 1;  // round up to the next odd value, as sliders step up
            why += std::string(why.empty() ? "" : ", ") + "must be odd";
        }
    } else if (info.step > 1) {
        const long long step = static_cast<long long>(info.step);
        const long long snapped = lo + ((i - lo + step / 2) / step) * step;
        const long long fixed = snapped > hi ? snapped - step : snapped;
        if (fixed != i) {
            i = fixed;
            why += std::string(why.empty() ? "" : ", ") + "step " + std::to_string(step);
        }
    }
    Coerced out{Value{i}, {}};
    if (i != original) out.note = info.key + ": " + std::to_string(original) + " became " + std::to_string(i) + " (" + why + ")";
    return out;
}

std::string nearest(std::string_view key, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t bestDistance = std::string::npos;
    for (const auto& c : candidates) {
        std::size_t d = text::editDistance(key, c);
        // Also match on the last component, so "window" suggests "sad.window".
        const auto dot = c.rfind('.');
        if (dot != std::string::npos) d = std::min(d, text::editDistance(key, std::string_view(c).substr(dot + 1)) + 1);
        if (d < bestDistance) {
            bestDistance = d;
            best = c;
        }
    }
    const std::size_t limit = std::max<std::size_t>(2, key.size() / 3);
    return bestDistance <= limit ? best : std::string();
}

}  // namespace parallax::param
