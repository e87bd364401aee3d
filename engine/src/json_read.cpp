#include "json_read.h"

namespace texview::json {

namespace {

constexpr std::size_t kShownChars = 40;

// Appends j to out until out holds more than `limit` characters. Recursion is bounded by the
// limit (every level adds a bracket), not by the value's depth.
void appendBounded(const Json& j, std::string& out, std::size_t limit) {
    if (out.size() > limit) return;
    if (j.is_string()) {
        const std::string& s = j.get_ref<const std::string&>();
        const Json cut = s.size() > limit ? Json(s.substr(0, limit)) : Json();
        out += (cut.is_null() ? j : cut).dump(-1, ' ', false, Json::error_handler_t::replace);
        return;
    }
    if (!j.is_structured()) {
        out += j.dump();
        return;
    }
    out += j.is_array() ? "[" : "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end() && out.size() <= limit; ++it) {
        out += first ? "" : ",";
        first = false;
        if (j.is_object()) out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) + ":";
        appendBounded(it.value(), out, limit);
    }
    out += j.is_array() ? "]" : "}";
}

// The parser's own words without its "[json.exception...] parse error at ...: " prefix.
std::string parserMessage(const std::string& what) {
    const std::size_t start = what.find("parse error");
    const std::size_t colon = what.find(": ", start == std::string::npos ? 0 : start);
    return colon == std::string::npos ? what : what.substr(colon + 2);
}

}  // namespace

std::string position(std::string_view text, std::size_t byte) {
    const std::size_t at = std::min(byte > 0 ? byte - 1 : 0, text.size());
    std::size_t line = 1, lineStart = 0;
    for (std::size_t i = 0; i < at; ++i)
        if (text[i] == '\n') {
            ++line;
            lineStart = i + 1;
        }
    return "line " + std::to_string(line) + ", column " + std::to_string(at - lineStart + 1);
}

std::string depthError(std::string_view text, int depthAlready) {
    int depth = depthAlready;
    bool inString = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxDepth)
                return position(text, i + 1) + ": nested deeper than " + std::to_string(kMaxDepth) + " levels";
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return "";
}

bool parse(std::string_view text, Json& out, std::string& error, int depthAlready) {
    error = depthError(text, depthAlready);
    if (!error.empty()) return false;
    try {
        out = Json::parse(text.begin(), text.end());
        return true;
    } catch (const Json::parse_error& e) {
        error = position(text, e.byte) + ": " + parserMessage(e.what());
    } catch (const Json::exception& e) {  // e.g. 1e400, a number too large for a double
        const std::string what = e.what();
        const std::size_t close = what.find("] ");
        error = close == std::string::npos ? what : what.substr(close + 2);
    }
    return false;
}

std::string shown(const Json& j) {
    std::string s;
    appendBounded(j, s, kShownChars);
    if (s.size() > kShownChars) s = s.substr(0, kShownChars - 3) + "...";
    return s;
}

}  // namespace texview::json
