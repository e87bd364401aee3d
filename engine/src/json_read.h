#pragma once
// JSON reading shared by every loader (scene files, --set values, camera paths): one parse entry
// that bounds nesting depth before nlohmann sees the text, turns every parser exception into one
// line, and a bounded rendering of a value for error messages.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace texview::json {

using Json = nlohmann::ordered_json;

// No texview file nests deeper than 5 levels; anything past this is refused before parsing, so no
// recursive walk (the reader, a message, a dump) can exhaust the stack on hostile input.
constexpr int kMaxDepth = 32;

// "" or the first structural problem: "line L, column C: nested deeper than 32 levels" for the
// first bracket past kMaxDepth, or "render.width: duplicate key (line L, column C)" for a key
// an object already has (keys compared as written). `depthAlready` is the nesting the text will
// sit under (a --set value under its path).
std::string depthError(std::string_view text, int depthAlready = 0);

// "line L, column C" of a 1-based byte offset.
std::string position(std::string_view text, std::size_t byte);

// Parses `text`; on failure returns false and sets `error` to "line L, column C: what" (or the
// depth message), never the parser's exception text.
bool parse(std::string_view text, Json& out, std::string& error, int depthAlready = 0);

// The 0-based offset of the first byte that is not valid UTF-8, or npos.
std::size_t invalidUtf8At(std::string_view text);

// A value as it would appear in the file, cut to about 40 characters: never serialises more
// than that, however large or deep the value, and never throws (invalid UTF-8 is replaced).
// Numbers are written in their shortest form that reads back the same ("1e+10", "1e+23").
std::string shown(const Json& j);
std::string shortestNumber(double v);

}  // namespace texview::json
