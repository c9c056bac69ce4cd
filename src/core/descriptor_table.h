// Helpers for the descriptor tables (textures, line families): a table built once and checked to
// list its entries in the order of their enum, lookup by name, and Markdown cells for the
// generated docs.
#pragma once

#include "core/error.h"

#include <string>
#include <string_view>
#include <vector>

namespace isoink {

// The table `make()` returns, built on first use; entry i must describe enum value i (`type`).
template <class Entry>
std::vector<Entry> checked_table(std::vector<Entry> (*make)()) {
    std::vector<Entry> table = make();
    for (std::size_t i = 0; i < table.size(); ++i) ISOINK_CHECK(std::size_t(table[i].type) == i);
    return table;
}

// The entry whose `name` is `name`, or null.
template <class Entry>
const Entry* find_by_name(const std::vector<Entry>& table, std::string_view name) {
    for (const Entry& e : table)
        if (name == e.name) return &e;
    return nullptr;
}

// Text for a Markdown table cell: a '|' inside would end the cell.
inline std::string markdown_cell(std::string_view text) {
    std::string out;
    for (char c : text) {
        if (c == '|') out += '\\';
        out += c;
    }
    return out;
}

}  // namespace isoink
