#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace parallax::cli {

ProgressBar::ProgressBar(std::string label, std::int64_t total) : m_label(std::move(label)), m_total(total), m_tty(::isatty(2) == 1) {}

double ProgressBar::elapsedS() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void ProgressBar::update(std::int64_t done) {
    if (!m_tty) return;
    const auto now = std::chrono::steady_clock::now();
    if (done != m_total && now - m_lastDraw < std::chrono::milliseconds(100)) return;
    m_lastDraw = now;
    const double fps = done / std::max(elapsedS(), 1e-9);
    constexpr int kWidth = 30;
    std::string bar;
    if (m_total > 0) {
        const int filled = static_cast<int>(kWidth * done / m_total);
        bar = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] ";
        std::fprintf(stderr, "\r%s %s%lld/%lld  %.1f frames/s ", m_label.c_str(), bar.c_str(), static_cast<long long>(done),
                     static_cast<long long>(m_total), fps);
    } else {
        std::fprintf(stderr, "\r%s %lld frames  %.1f frames/s ", m_label.c_str(), static_cast<long long>(done), fps);
    }
    std::fflush(stderr);
}

void ProgressBar::finish() {
    if (m_tty) std::fprintf(stderr, "\n");
}

}  // namespace parallax::cli
