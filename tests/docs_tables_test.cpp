// The key tables of docs/scene.md are generated from the descriptor tables in src/: each lies
// between "<!-- generated: NAME" and "<!-- end: NAME -->". This test fails when a table drifts
// from its source, and with ISOINK_UPDATE_DOCS=1 rewrites the file instead.
#include "core/atomic_file.h"
#include "lines/line_families.h"
#include "strokes/texture_table.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace isoink {
namespace {

const std::string scene_md = std::string(ISOINK_SOURCE_DIR) + "/docs/scene.md";

std::string read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Compares (or, when updating, replaces) the block NAME of docs/scene.md with `table`.
void check_block(const std::string& name, const std::string& table) {
    std::string doc = read_all(scene_md);
    const std::string open = "<!-- generated: " + name, close = "<!-- end: " + name + " -->";
    const std::size_t a = doc.find(open);
    ASSERT_NE(a, std::string::npos) << scene_md << " has no block " << open;
    const std::size_t body = doc.find("-->\n", a);
    const std::size_t b = doc.find(close, a);
    ASSERT_NE(b, std::string::npos) << scene_md << " has no " << close;
    const std::size_t from = body + 4;
    const std::string current = doc.substr(from, b - from);
    if (std::getenv("ISOINK_UPDATE_DOCS")) {
        doc.replace(from, b - from, table);
        write_text_file(scene_md, doc);
        return;
    }
    EXPECT_EQ(current, table) << scene_md << ": the " << name
                              << " table differs from its source; run the test with "
                                 "ISOINK_UPDATE_DOCS=1 to regenerate it";
}

TEST(Docs, TextureTablesAreGeneratedFromTheTextureTable) {
    check_block("texture_kinds", texture_kinds_markdown());
    check_block("texture_keys", texture_keys_markdown());
}

TEST(Docs, LineFamilyTableIsGeneratedFromTheFamilyTable) {
    check_block("line_families", line_families_markdown());
    check_block("line_family_keys", line_family_keys_markdown());
}

TEST(Docs, EveryTextureKeyNamesADefaultAndAType) {
    const TextureParams defaults;
    for (const TextureKey& k : texture_keys()) {
        EXPECT_FALSE(k.value_text(defaults).empty()) << k.name;
        EXPECT_NE(k.used_by, 0u) << k.name << " is used by no texture";
        EXPECT_FALSE(k.used_by_type(TextureType::none)) << k.name;
    }
    // Values read back exactly (reports state what was used), and stay short in the docs.
    TextureParams p;
    p.spacing_mm = 0.1 + 0.2;
    for (const TextureKey& k : texture_keys())
        if (std::string(k.name) == "spacing_mm") {
            EXPECT_EQ(std::strtod(k.value_text(p).c_str(), nullptr), 0.1 + 0.2);
            EXPECT_EQ(k.value_text(defaults), "4");
        }
}

}  // namespace
}  // namespace isoink
