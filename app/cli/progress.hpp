#pragma once
/// A one-line progress bar with frames/s, drawn on stderr only when it is a terminal.
#include <chrono>
#include <cstdint>
#include <string>

namespace parallax::cli {

class ProgressBar {
public:
    ProgressBar(std::string label, std::int64_t total);
    void update(std::int64_t done);
    void finish();
    double elapsedS() const;

private:
    std::string m_label;
    std::int64_t m_total;
    bool m_tty;
    std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point m_lastDraw{};
};

}  // namespace parallax::cli
