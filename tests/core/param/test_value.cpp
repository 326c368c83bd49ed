#include <gtest/gtest.h>

#include "param/value.hpp"

using namespace parallax;
using namespace parallax::param;

namespace {
Info oddWindow() {
    Info i;
    i.key = "sad.window";
    i.type = Type::Int;
    i.min = 3;
    i.max = 31;
    i.odd = true;
    i.step = 2;
    return i;
}
Info ratio() {
    Info i;
    i.key = "rectify.alpha";
    i.type = Type::Double;
    i.min = 0;
    i.max = 1;
    i.step = 0.05;
    return i;
}
}  // namespace

TEST(ParamValue, ParsesEachType) {
    EXPECT_EQ(std::get<long long>(*parseText(oddWindow(), " 7 ")), 7);
    EXPECT_FALSE(parseText(oddWindow(), "7.5").isOk());
    EXPECT_NE(parseText(oddWindow(), "7.5").error().find("fractional"), std::string::npos);
    EXPECT_FALSE(parseText(oddWindow(), "seven").isOk());
    EXPECT_DOUBLE_EQ(std::get<double>(*parseText(ratio(), "0.25")), 0.25);
    Info b{"rectify.enabled", "", "", "", Type::Bool};
    EXPECT_EQ(std::get<bool>(*parseText(b, "off")), false);
    EXPECT_EQ(std::get<bool>(*parseText(b, "TRUE")), true);
    EXPECT_FALSE(parseText(b, "maybe").isOk());
    Info e{"stereo.algorithm", "", "", "", Type::Enum};
    e.choices = {"bm", "sgbm"};
    EXPECT_EQ(std::get<std::string>(*parseText(e, "sgbm")), "sgbm");
    const auto bad = parseText(e, "sgmb");
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.error().find("did you mean 'sgbm'"), std::string::npos) << bad.error();
}

TEST(ParamValue, StrictValidationNamesTheViolation) {
    EXPECT_TRUE(validate(oddWindow(), Value{7LL}).isOk());
    const Status even = validate(oddWindow(), Value{8LL});
    ASSERT_FALSE(even.isOk());
    EXPECT_NE(even.message().find("sad.window"), std::string::npos);
    EXPECT_NE(even.message().find("odd"), std::string::npos);
    const Status high = validate(oddWindow(), Value{33LL});
    ASSERT_FALSE(high.isOk());
    EXPECT_NE(high.message().find("out of range [3, 31]"), std::string::npos) << high.message();
    EXPECT_FALSE(validate(oddWindow(), Value{std::string("7")}).isOk());
    EXPECT_FALSE(validate(ratio(), Value{1.5}).isOk());
}

TEST(ParamValue, CoercionSnapsToNearestValidValue) {
    auto c = coerce(oddWindow(), Value{16LL});
    ASSERT_TRUE(c.isOk());
    EXPECT_EQ(std::get<long long>(c->value), 17);
    EXPECT_NE(c->note.find("must be odd"), std::string::npos);
    EXPECT_EQ(std::get<long long>(coerce(oddWindow(), Value{100LL})->value), 31);
    EXPECT_EQ(std::get<long long>(coerce(oddWindow(), Value{-4LL})->value), 3);
    EXPECT_TRUE(coerce(oddWindow(), Value{9LL})->note.empty());
    EXPECT_DOUBLE_EQ(std::get<double>(coerce(ratio(), Value{0.31})->value), 0.3);
    EXPECT_DOUBLE_EQ(std::get<double>(coerce(ratio(), Value{7.0})->value), 1.0);
    EXPECT_FALSE(coerce(oddWindow(), Value{std::string("x")}).isOk());
}

TEST(ParamValue, AGridValueIsAPlainNumberAndOnTheGridNeedsNoNote) {
    // 12 x 0.05 computes as 0.6000000000000001; the value is 0.6 exactly, and 0.6 itself is no change.
    EXPECT_EQ(std::get<double>(coerce(ratio(), Value{0.61})->value), 0.6);
    EXPECT_TRUE(coerce(ratio(), Value{0.6})->note.empty());
    EXPECT_TRUE(coerce(ratio(), Value{0.6000000000000001})->note.empty());  // what a slider at position 12 sends
    // Near 0 on a grid from a negative minimum: -0.3 + 3 x 0.1 is 5.55e-17, the value 0.
    Info offset = ratio();
    offset.min = -0.3;
    offset.step = 0.1;
    EXPECT_EQ(std::get<double>(coerce(offset, Value{0.02})->value), 0.0);
    EXPECT_EQ(std::get<double>(coerce(offset, Value{-0.19})->value), -0.2);
}

TEST(ParamValue, NearestSuggestsCloseKeysOnly) {
    const std::vector<std::string> keys = {"sad.window", "census.window", "stereo.num_disparities"};
    EXPECT_EQ(nearest("sad.windw", keys), "sad.window");
    EXPECT_EQ(nearest("stereo.num_disparity", keys), "stereo.num_disparities");
    EXPECT_EQ(nearest("completely.different", keys), "");
}
