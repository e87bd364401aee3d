#include "json_read.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <vector>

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
    // One pass over the text's structure (strings skipped), before any tree is built. Each open
    // object remembers its keys as written, so a repeated key is found with its path.
    struct Frame {
        bool object;
        std::set<std::string_view> keys;
        std::string_view key;    // the member being read (object)
        std::size_t index = 0;   // the element being read (array)
        bool expectKey = true;
    };
    std::vector<Frame> frames;
    int depth = depthAlready;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '"') {
            const std::size_t start = ++i;
            for (; i < text.size() && text[i] != '"'; ++i)
                if (text[i] == '\\') ++i;
            if (frames.empty() || !frames.back().object || !frames.back().expectKey) continue;
            Frame& f = frames.back();
            f.key = text.substr(start, std::min(i, text.size()) - start);
            f.expectKey = false;
            if (!f.keys.insert(f.key).second) {
                std::string path;
                for (std::size_t k = 0; k + 1 < frames.size(); ++k)
                    path += frames[k].object ? (path.empty() ? "" : ".") + std::string(frames[k].key)
                                             : "[" + std::to_string(frames[k].index) + "]";
                path += (path.empty() ? "" : ".") + std::string(f.key);
                return path + ": duplicate key (" + position(text, start) + ")";
            }
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxDepth)
                return position(text, i + 1) + ": nested deeper than " + std::to_string(kMaxDepth) + " levels";
            frames.push_back(Frame{c == '{', {}, {}, 0, true});
        } else if (c == ']' || c == '}') {
            --depth;
            if (!frames.empty()) frames.pop_back();
        } else if (c == ',' && !frames.empty()) {
            Frame& f = frames.back();
            if (f.object) f.expectKey = true;
            else ++f.index;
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

std::size_t invalidUtf8At(std::string_view text) {
    std::size_t i = 0;
    while (i < text.size()) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
        if (n == 0 || i + n > text.size() || (n == 2 && c < 0xc2)) return i;
        std::uint32_t cp = n == 1 ? c : c & (0x7f >> n);
        for (std::size_t k = 1; k < n; ++k) {
            const unsigned char t = static_cast<unsigned char>(text[i + k]);
            if ((t >> 6) != 0x2) return i;
            cp = (cp << 6) | (t & 0x3f);
        }
        // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8 either.
        if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff))
            return i;
        i += n;
    }
    return std::string_view::npos;
}

std::string shortestNumber(double v) {
    char buf[32];
    for (int precision = 1; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string shown(const Json& j) {
    if (j.is_number_float()) return shortestNumber(j.get<double>());
    std::string s;
    appendBounded(j, s, kShownChars);
    if (s.size() > kShownChars) s = s.substr(0, kShownChars - 3) + "...";
    return s;
}

}  // namespace texview::json
