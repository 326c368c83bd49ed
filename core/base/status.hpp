#pragma once
/// Result/Status: expected failures (missing file, bad value, busy device) travel as values with a
/// message that names the thing and the place. The core never throws these across module boundaries.
/// Both are [[nodiscard]]: an error dropped on the floor is a bug (write `(void)` with the reason where it is not).
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace parallax {

class [[nodiscard]] Status {
public:
    Status() = default;
    static Status ok() { return {}; }
    static Status error(std::string message) { return Status(std::move(message)); }

    bool isOk() const { return !m_message.has_value(); }
    explicit operator bool() const { return isOk(); }
    const std::string& message() const {
        static const std::string kEmpty;
        return m_message ? *m_message : kEmpty;
    }

private:
    explicit Status(std::string message) : m_message(std::move(message)) {}
    std::optional<std::string> m_message;
};

/// A value or the error that prevented it.
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : m_data(std::move(value)) {}           // NOLINT: implicit by design
    Result(Status error) : m_data(std::move(error)) {}      // NOLINT: must be an error status
    static Result failure(std::string message) { return Result(Status::error(std::move(message))); }

    bool isOk() const { return std::holds_alternative<T>(m_data); }
    explicit operator bool() const { return isOk(); }
    T& value() & { return std::get<T>(m_data); }
    const T& value() const& { return std::get<T>(m_data); }
    T&& value() && { return std::get<T>(std::move(m_data)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    const std::string& error() const { return std::get<Status>(m_data).message(); }
    Status status() const { return isOk() ? Status::ok() : std::get<Status>(m_data); }

private:
    std::variant<T, Status> m_data;
};

}  // namespace parallax
