#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "config/config_io.hpp"
#include "config/registry.hpp"
#include "support/test_support.hpp"

using namespace parallax;
using namespace parallax::config;

namespace {

const ConfigIssue* findIssue(const LoadResult& r, const std::string& needle) {
    for (const auto& i : r.issues)
        if (i.message.find(needle) != std::string::npos) return &i;
    return nullptr;
}

}  // namespace

TEST(Registry, EveryDefaultIsValidAndKeysAreUnique) {
    const auto& reg = Registry::instance();
    ASSERT_GT(reg.entries().size(), 10u);
    std::set<std::string> keys;
    for (const auto& e : reg.entries()) {
        EXPECT_TRUE(keys.insert(e.info.key).second) << "duplicate key " << e.info.key;
        EXPECT_TRUE(param::validate(e.info, e.defaultValue).isOk()) << e.info.key << " default is invalid";
        EXPECT_FALSE(e.info.help.empty()) << e.info.key << " has no help text";
        EXPECT_FALSE(e.info.label.empty()) << e.info.key << " has no label";
        EXPECT_NE(e.info.key.find('.'), std::string::npos) << e.info.key << " has no group";
    }
    for (const char* k : {"stereo.algorithm", "stereo.min_disparity", "stereo.num_disparities", "stereo.threads"})
        EXPECT_NE(reg.find(k), nullptr) << k;
}

// Issue 16: metadata nothing read (a drone key on 64 keys, an apply policy no key had) is gone; what is left is used:
// every apply policy by some key (the panel applies Live keys while dragging, OnRelease ones on release), a step
// only where the panel and validation use it, choices only on enums, odd only on ints.
TEST(Registry, EveryMetadataValueIsUsed) {
    std::set<param::Apply> policies;
    for (const auto& e : Registry::instance().entries()) {
        policies.insert(e.info.apply);
        EXPECT_EQ(!e.info.choices.empty(), e.info.type == param::Type::Enum) << e.info.key;
        if (e.info.odd) {
            EXPECT_EQ(e.info.type, param::Type::Int) << e.info.key;
        }
        if (e.info.type == param::Type::Int) {
            EXPECT_GE(e.info.step, 1) << e.info.key;
        }
        if (e.info.type == param::Type::Bool || e.info.type == param::Type::Enum) {
            EXPECT_FALSE(e.info.hasRange()) << e.info.key;
        }
    }
    EXPECT_EQ(policies, (std::set<param::Apply>{param::Apply::Live, param::Apply::OnRelease}));
}

// Issue 17: keys that do nothing in the current state are said to; the conditions name real keys and values.
TEST(Registry, AppliesWhenNamesRealKeysAndSaysWhyAKeyDoesNothing) {
    const auto& reg = Registry::instance();
    for (const auto& e : reg.entries())
        for (const auto& c : e.info.appliesWhen) {
            const Entry* other = reg.find(c.key);
            ASSERT_NE(other, nullptr) << e.info.key << " depends on unknown " << c.key;
            for (const auto& v : c.values) {
                PipelineConfig probe;
                EXPECT_TRUE(reg.setFromText(probe, c.key + "=" + v)) << e.info.key << ": " << c.key << " has no value " << v;
            }
        }
    PipelineConfig census;  // the default matcher
    ASSERT_EQ(census.stereo.algorithm, stereo::Algorithm::Census);
    const auto sad = reg.inactiveReason(*reg.find("sad.window"), census);
    ASSERT_TRUE(sad);
    EXPECT_EQ(*sad, "only with stereo.algorithm sad and mode.enabled false (now stereo.algorithm census)");
    EXPECT_FALSE(reg.inactiveReason(*reg.find("census.window"), census));
    EXPECT_FALSE(reg.inactiveReason(*reg.find("shd.window"), census));
    // With the speed-dependent mode the mode's two windows replace each matcher's own (pipeline.cpp, withWindow).
    PipelineConfig switching = census;
    switching.mode.enabled = true;
    const auto shd = reg.inactiveReason(*reg.find("shd.window"), switching);
    ASSERT_TRUE(shd);
    EXPECT_EQ(*shd, "only with stereo.algorithm census and mode.enabled false (now mode.enabled true)");
    EXPECT_TRUE(reg.inactiveReason(*reg.find("bm.block_size"), switching));
    EXPECT_FALSE(reg.inactiveReason(*reg.find("census.window"), switching));  // the descriptor is not a mode window
    PipelineConfig off = census;
    off.guided.enabled = false;
    EXPECT_TRUE(reg.inactiveReason(*reg.find("guided.epsilon"), off));
    EXPECT_FALSE(reg.inactiveReason(*reg.find("guided.enabled"), off));
    EXPECT_FALSE(reg.inactiveReason(*reg.find("stereo.num_disparities"), off));
}

TEST(Registry, GetAndSetReachTheStructFields) {
    PipelineConfig c;
    ASSERT_TRUE(Registry::instance().set(c, "stereo.num_disparities", param::Value{96LL}).isOk());
    EXPECT_EQ(c.stereo.numDisparities, 96);
    ASSERT_TRUE(Registry::instance().set(c, "stereo.algorithm", param::Value{std::string("bm")}).isOk());
    EXPECT_EQ(c.stereo.algorithm, stereo::Algorithm::Bm);
    ASSERT_TRUE(Registry::instance().set(c, "rectify.alpha", param::Value{0.5}).isOk());
    EXPECT_EQ(c.rectify.alpha, 0.5);
    EXPECT_FALSE(Registry::instance().set(c, "bm.block_size", param::Value{6LL}).isOk());
    EXPECT_EQ(c.bm.blockSize, stereo::BmParams{}.blockSize);
    EXPECT_EQ(Registry::instance().differences(PipelineConfig{}, c),
              (std::vector<std::string>{"rectify.alpha", "stereo.algorithm", "stereo.num_disparities"}));
}

TEST(ConfigFile, SaveThenLoadRoundTripsExactly) {
    // Random valid values for every key, including awkward doubles.
    std::mt19937 rng(7);
    PipelineConfig c;
    for (const auto& e : Registry::instance().entries()) {
        param::Value v = e.defaultValue;
        switch (e.info.type) {
            case param::Type::Int: v = static_cast<long long>(std::uniform_int_distribution<long long>(
                                           static_cast<long long>(e.info.min), static_cast<long long>(e.info.max))(rng)); break;
            case param::Type::Double: v = std::uniform_real_distribution<double>(e.info.min, e.info.max)(rng); break;
            case param::Type::Bool: v = !std::get<bool>(e.defaultValue); break;
            case param::Type::Enum: v = e.info.choices.back(); break;
        }
        auto coerced = param::coerce(e.info, v);
        ASSERT_TRUE(coerced.isOk());
        if (e.info.type == param::Type::Double) coerced->value = v;  // keep the unsnapped double: harder to round-trip
        e.set(c, coerced->value);
    }
    // Keep the cross-field rules satisfied (config_io's crossCheck).
    c.sgbm.p2 = c.sgbm.p1 + 1000;
    c.sgm.p2 = std::max(c.sgm.p2, c.sgm.p1 + 1);
    c.mavlink.minDistanceCm = std::min(c.mavlink.minDistanceCm, static_cast<int>(c.ground.farthestM * 100) - 1);
    const std::string path = test::scratchDir() + "/config.yaml";
    ASSERT_TRUE(saveConfigFile(c, path).isOk());
    const LoadResult r = loadConfigFile(path);
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_TRUE(Registry::instance().differences(c, *r.config).empty());
    EXPECT_EQ(configToYaml(*r.config), configToYaml(c));
}

TEST(ConfigFile, UnknownKeyIsReportedWithLineColumnAndSuggestion) {
    const LoadResult r = loadConfigText("schema_version: 1\nstereo:\n  num_disparitis: 64\n", "a.yaml");
    ASSERT_FALSE(r.config.has_value());
    const ConfigIssue* i = findIssue(r, "unknown parameter 'stereo.num_disparitis'");
    ASSERT_NE(i, nullptr) << r.report();
    EXPECT_EQ(i->line, 3);
    EXPECT_EQ(i->column, 3);
    EXPECT_NE(i->message.find("did you mean 'stereo.num_disparities'"), std::string::npos);
    EXPECT_EQ(i->text().substr(0, 11), "a.yaml:3:3:");
}

TEST(ConfigFile, UnknownSectionSuggestsTheNearestOne) {
    const LoadResult r = loadConfigText("schema_version: 1\nstereo: {}\nsgbn:\n  block_size: 5\n", "b.yaml");
    const ConfigIssue* i = findIssue(r, "unknown section 'sgbn'");
    ASSERT_NE(i, nullptr) << r.report();
    EXPECT_EQ(i->line, 3);
    EXPECT_NE(i->message.find("'sgbm'"), std::string::npos);
}

TEST(ConfigFile, WrongTypeAndOutOfRangeAreReportedAtTheValue) {
    const LoadResult r = loadConfigText(
        "schema_version: 1\nstereo:\n  algorithm: sgbm\n  num_disparities: lots\n  min_disparity: 999\nbm:\n  block_size: 8\n"
        "  uniqueness_ratio: \"15\"\n",
        "c.yaml");
    ASSERT_FALSE(r.config.has_value());
    const ConfigIssue* type = findIssue(r, "stereo.num_disparities: expected an integer, got 'lots'");
    ASSERT_NE(type, nullptr) << r.report();
    EXPECT_EQ(type->line, 4);
    EXPECT_EQ(type->column, 20);
    const ConfigIssue* range = findIssue(r, "stereo.min_disparity: 999 is out of range [-128, 128]");
    ASSERT_NE(range, nullptr) << r.report();
    EXPECT_EQ(range->line, 5);
    const ConfigIssue* odd = findIssue(r, "bm.block_size: 8 must be odd");
    ASSERT_NE(odd, nullptr) << r.report();
    EXPECT_EQ(odd->line, 7);
    EXPECT_NE(findIssue(r, "quoted string"), nullptr) << r.report();
    // A million disparities (an out-of-memory-sized request) is refused by the range, before any matcher exists.
    const LoadResult huge = loadConfigText("schema_version: 1\nstereo:\n  num_disparities: 1000000\n", "huge.yaml");
    ASSERT_FALSE(huge.config.has_value());
    EXPECT_NE(findIssue(huge, "stereo.num_disparities: 1000000 is out of range [1, 256]"), nullptr) << huge.report();
    EXPECT_EQ(r.issues.size(), 4u) << r.report();  // every problem in one report
}

TEST(ConfigFile, MissingRequiredPartsAreReported) {
    const LoadResult noVersion = loadConfigText("stereo:\n  algorithm: bm\n", "d.yaml");
    ASSERT_NE(findIssue(noVersion, "missing required key 'schema_version'"), nullptr) << noVersion.report();
    const LoadResult noSection = loadConfigText("schema_version: 1\nbm:\n  block_size: 9\n", "e.yaml");
    ASSERT_NE(findIssue(noSection, "missing required section 'stereo'"), nullptr) << noSection.report();
    const LoadResult future = loadConfigText("schema_version: 7\nstereo: {}\n", "f.yaml");
    const ConfigIssue* v = findIssue(future, "schema_version 7 is not supported");
    ASSERT_NE(v, nullptr) << future.report();
    EXPECT_EQ(v->line, 1);
    EXPECT_EQ(v->column, 17);
}

TEST(ConfigFile, SyntaxErrorNamesTheLine) {
    const LoadResult r = loadConfigText("schema_version: 1\nstereo:\n  algorithm: [bm\n", "g.yaml");
    ASSERT_FALSE(r.config.has_value());
    ASSERT_EQ(r.issues.size(), 1u);
    EXPECT_NE(r.issues[0].message.find("YAML syntax error"), std::string::npos);
    EXPECT_GE(r.issues[0].line, 3);
}

TEST(ConfigFile, DuplicateAndCrossFieldProblems) {
    const LoadResult dup = loadConfigText("schema_version: 1\nstereo: {num_disparities: 64}\nsgbm: {p1: 100, p2: 50}\n", "h.yaml");
    ASSERT_NE(findIssue(dup, "sgbm.p2 (50) must be greater than sgbm.p1 (100)"), nullptr) << dup.report();
}

TEST(ConfigFile, PartialFileTakesDefaultsForTheRest) {
    const LoadResult r = loadConfigText("schema_version: 1\nstereo:\n  algorithm: bm\n", "i.yaml");
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_EQ(r.config->stereo.algorithm, stereo::Algorithm::Bm);
    EXPECT_EQ(r.config->stereo.numDisparities, stereo::StereoParams{}.numDisparities);
}

TEST(ConfigFile, AKeyAMatcherGotForItselfKeepsWhatOldFilesAndSetsMeant) {
    // sgm.lr_check split from refine.lr_check: a file or --set that gives only the shared key still sets sgm's.
    for (const InheritedKey& k : kInheritedKeys) {
        const Entry* key = Registry::instance().find(k.key);
        const Entry* from = Registry::instance().find(k.from);
        ASSERT_TRUE(key && from) << k.key << " / " << k.from;
        EXPECT_EQ(key->info.type, from->info.type) << k.key;
        EXPECT_EQ(key->info.min, from->info.min) << k.key;
        EXPECT_EQ(key->info.max, from->info.max) << k.key;
    }
    EXPECT_EQ(PipelineConfig{}.sgm.lrCheck, 2);
    EXPECT_EQ(PipelineConfig{}.refine.lrCheck, 1);
    LoadResult r = loadConfigText("schema_version: 1\nstereo:\n  algorithm: sgm\nrefine:\n  lr_check: -1\n", "old.yaml");
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_EQ(r.config->sgm.lrCheck, -1);  // an old file that turned the check off keeps it off
    r = loadConfigText("schema_version: 1\nstereo:\n  algorithm: sgm\nrefine:\n  lr_check: 0\nsgm:\n  lr_check: 3\n", "new.yaml");
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_EQ(r.config->sgm.lrCheck, 3);  // each its own when both are given
    EXPECT_EQ(r.config->refine.lrCheck, 0);
    r = loadConfigText("schema_version: 1\nstereo:\n  algorithm: sgm\n", "partial.yaml");
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_EQ(r.config->sgm.lrCheck, 2);  // neither: the default
    // A saved config holds both and reads back the same.
    PipelineConfig saved;
    saved.refine.lrCheck = 4;
    saved.sgm.lrCheck = 0;
    r = loadConfigText(configToYaml(saved), "saved.yaml");
    ASSERT_TRUE(r.config.has_value()) << r.report();
    EXPECT_EQ(r.config->sgm.lrCheck, 0);
    EXPECT_EQ(r.config->refine.lrCheck, 4);
    PipelineConfig c;
    ASSERT_TRUE(applyOverrides(c, {"stereo.algorithm=sgm", "refine.lr_check=-1"}).isOk());
    EXPECT_EQ(c.sgm.lrCheck, -1);
    ASSERT_TRUE(applyOverrides(c, {"sgm.lr_check=3", "refine.lr_check=0"}).isOk());
    EXPECT_EQ(c.sgm.lrCheck, 3);
    EXPECT_EQ(c.refine.lrCheck, 0);
}

TEST(ConfigFile, MissingFileIsAnIssueNotACrash) {
    const LoadResult r = loadConfigFile("/nonexistent/parallax.yaml");
    ASSERT_FALSE(r.config.has_value());
    EXPECT_NE(r.report().find("/nonexistent/parallax.yaml: cannot open"), std::string::npos);
}

TEST(ConfigFile, AtomicSaveLeavesNoTemporaryBehind) {
    const std::string dir = test::scratchDir();
    ASSERT_TRUE(saveConfigFile(PipelineConfig{}, dir + "/c.yaml").isOk());
    EXPECT_TRUE(std::filesystem::exists(dir + "/c.yaml"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/c.yaml.tmp"));
    EXPECT_FALSE(saveConfigFile(PipelineConfig{}, dir + "/missing/dir/c.yaml").isOk());
}

TEST(Overrides, CoerceAndReport) {
    PipelineConfig c;
    auto notes = applyOverrides(c, {"bm.block_size=16", "stereo.algorithm=bm", "stereo.num_disparities=1000"});
    ASSERT_TRUE(notes.isOk()) << notes.error();
    EXPECT_EQ(c.bm.blockSize, 17);
    EXPECT_EQ(c.stereo.algorithm, stereo::Algorithm::Bm);
    EXPECT_EQ(c.stereo.numDisparities, 256);
    ASSERT_EQ(notes->size(), 2u);
    EXPECT_NE((*notes)[0].find("16 became 17"), std::string::npos) << (*notes)[0];
}

TEST(Overrides, AValueOnTheStepsGridIsKeptAsWrittenAndOneOffItIsSnappedToAPlainNumber) {
    // 0.6 on opening.min_valid_share's 0.05 grid computes as 12 x 0.05 = 0.6000000000000001: kept as 0.6, no note.
    PipelineConfig c;
    auto notes = applyOverrides(c, {"opening.min_valid_share=0.6"});
    ASSERT_TRUE(notes.isOk()) << notes.error();
    EXPECT_TRUE(notes->empty()) << notes->front();
    EXPECT_EQ(c.opening.minValidShare, 0.6);
    notes = applyOverrides(c, {"opening.min_valid_share=0.63"});
    ASSERT_TRUE(notes.isOk()) << notes.error();
    ASSERT_EQ(notes->size(), 1u);
    EXPECT_NE((*notes)[0].find("0.63 became 0.65 "), std::string::npos) << (*notes)[0];
    EXPECT_EQ(c.opening.minValidShare, 0.65);
    // A default off its step's grid is still what setting it to the default gives (it became 0.00101).
    notes = applyOverrides(c, {"guided.epsilon=0.001", "fuzzy.a2_fraction=0.6666666666666666"});
    ASSERT_TRUE(notes.isOk()) << notes.error();
    EXPECT_TRUE(notes->empty()) << notes->front();
    EXPECT_EQ(c.guided.epsilon, PipelineConfig{}.guided.epsilon);
    EXPECT_EQ(c.fuzzy.a2Fraction, PipelineConfig{}.fuzzy.a2Fraction);
}

TEST(Overrides, AnyErrorAppliesNothing) {
    PipelineConfig c;
    auto r = applyOverrides(c, {"stereo.num_disparities=32", "stereo.algoritm=bm", "bm.block_size=x"});
    ASSERT_FALSE(r.isOk());
    EXPECT_NE(r.error().find("did you mean 'stereo.algorithm'"), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("bm.block_size: expected an integer"), std::string::npos) << r.error();
    EXPECT_EQ(c.stereo.numDisparities, stereo::StereoParams{}.numDisparities);  // the good one was not applied either
    EXPECT_FALSE(applyOverrides(c, {"no_equals_sign"}).isOk());
}

TEST(ResolveConfig, FileThenOverridesThenCrossChecks) {
    const std::string dir = test::scratchDir();
    std::ofstream(dir + "/c.yaml") << "schema_version: 1\nstereo:\n  algorithm: sad\nsad:\n  window: 9\n";
    std::vector<std::string> notes;
    auto c = resolveConfig(dir + "/c.yaml", {"sad.window=12"}, notes);
    ASSERT_TRUE(c.isOk()) << c.error();
    EXPECT_EQ(c->stereo.algorithm, stereo::Algorithm::Sad);
    EXPECT_EQ(c->sad.window, 13);  // the override wins, coerced to odd
    ASSERT_EQ(notes.size(), 1u);
    PipelineConfig base;
    base.stereo.numDisparities = 32;
    auto b = resolveConfig("", {}, notes, base);
    ASSERT_TRUE(b.isOk());
    EXPECT_EQ(b->stereo.numDisparities, 32);  // no file: the base stays
    auto bad = resolveConfig("", {"sgbm.p1=100", "sgbm.p2=50"}, notes);
    ASSERT_FALSE(bad.isOk());
    EXPECT_NE(bad.error().find("sgbm.p2 (50) must be greater"), std::string::npos);
    EXPECT_NE(resolveConfig(dir + "/none.yaml", {}, notes).error().find("config not applied"), std::string::npos);
}

// Issue 15: a second YAML document or a key given twice was accepted silently (yaml-cpp keeps one of them).
TEST(ConfigFile, DuplicateKeysAndSecondDocumentsAreRefused) {
    const std::string base = configToYaml(PipelineConfig{});
    const LoadResult twoDocs = loadConfigText(base + "---\nschema_version: 1\n", "two.yaml");
    ASSERT_FALSE(twoDocs.config.has_value());
    EXPECT_NE(twoDocs.report().find("a second YAML document"), std::string::npos) << twoDocs.report();
    const LoadResult duplicate = loadConfigText("schema_version: 1\nstereo:\n  num_disparities: 64\n  num_disparities: 128\n", "dup.yaml");
    ASSERT_FALSE(duplicate.config.has_value());
    EXPECT_NE(duplicate.report().find("dup.yaml:4:3: key 'num_disparities' appears twice (first at 3:3)"), std::string::npos)
        << duplicate.report();
    EXPECT_TRUE(loadConfigText(base, "one.yaml").config.has_value());
}
