#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "base/strings.hpp"

using namespace parallax::text;

TEST(Strings, NaturalOrderSortsNumbersByValue) {
    std::vector<std::string> v = {"img10.png", "img2.png", "img1.png", "img010b.png", "img100.png"};
    std::sort(v.begin(), v.end(), naturalLess);
    EXPECT_EQ(v, (std::vector<std::string>{"img1.png", "img2.png", "img10.png", "img010b.png", "img100.png"}));
}

TEST(Strings, FormatDoubleRoundTripsExactly) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> dist(-1e6, 1e6);
    for (int i = 0; i < 1000; ++i) {
        const double v = dist(rng);
        EXPECT_EQ(std::stod(formatDouble(v)), v);
    }
    EXPECT_EQ(formatDouble(2.0), "2.0");
    EXPECT_EQ(formatDouble(0.1), "0.1");
}

TEST(Strings, EditDistance) {
    EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
    EXPECT_EQ(editDistance("", "abc"), 3u);
    EXPECT_EQ(editDistance("same", "same"), 0u);
}
