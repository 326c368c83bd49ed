#pragma once
/// Helpers shared by the tests: where ../shared/data is, scratch folders.
#include <string>

namespace parallax::test {

/// ../shared/data; empty when absent (tests then GTEST_SKIP with a message).
std::string sharedData();
/// sharedData()/relative, or empty when that file or folder is absent.
std::string sharedFile(const std::string& relative);
/// A fresh, empty scratch folder unique to the calling test.
std::string scratchDir();

}  // namespace parallax::test

#define PARALLAX_REQUIRE_SHARED(var, relative)                                                          \
    const std::string var = ::parallax::test::sharedFile(relative);                                     \
    if (var.empty()) GTEST_SKIP() << "shared data " << (relative) << " not found beside the checkout (../shared/data)"
