#include "scene_overrides.h"

#include "scene_tables.h"

#include <texview/fileio.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace texview::detail {

using Json = json::Json;

namespace {

struct PathStep {
    std::string key;      // empty for an index step
    std::size_t index = 0;
};

bool parsePath(const std::string& text, std::vector<PathStep>& steps) {
    std::size_t i = 0;
    while (i < text.size()) {
        std::size_t end = i;
        while (end < text.size() && text[end] != '.' && text[end] != '[') ++end;
        if (end == i) return false;
        steps.push_back({text.substr(i, end - i), 0});
        i = end;
        while (i < text.size() && text[i] == '[') {
            const std::size_t close = text.find(']', i);
            if (close == std::string::npos || close == i + 1) return false;
            std::size_t value = 0;
            for (std::size_t k = i + 1; k < close; ++k) {
                if (text[k] < '0' || text[k] > '9' || value > 100000000) return false;
                value = value * 10 + std::size_t(text[k] - '0');
            }
            steps.push_back({"", value});
            i = close + 1;
        }
        if (i < text.size()) {
            if (text[i] != '.' || i + 1 == text.size()) return false;
            ++i;
        }
    }
    return !steps.empty();
}

// Why a value that is not JSON is not a bare string either, or "". A word (phong, checker.png,
// 2k cube) is a string; text that opens like JSON or reads whole as a number (1e400, NaN, inf,
// [0,-20,) was meant as JSON, and taking it as a string would only blame the field's type.
std::string brokenJson(const std::string& value, const std::string& parseError) {
    const std::string shown = oneLine(value.size() > 40 ? value.substr(0, 37) + "..." : value);
    const std::size_t first = value.find_first_not_of(" \t");
    if (first != std::string::npos && std::strchr("[{\"", value[first]) != nullptr)
        return "not valid JSON (" + parseError + ")";
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size()) return "";
    if (std::isnan(v) || (std::isinf(v) && errno != ERANGE)) return shown + " is not a JSON number (JSON has no NaN or infinity)";
    if (std::isinf(v)) return shown + " overflows a double";
    return shown + " is not a JSON number";
}

}  // namespace

std::string applyOverride(Json& root, const std::string& fullText) {
    // The argument is echoed in messages, so it must be text: refuse bytes that are not UTF-8
    // (they would also make the scene unsavable), and cut a long one so no message grows with it.
    if (const std::size_t bad = json::invalidUtf8At(fullText); bad != std::string::npos)
        return "--set argument is not valid UTF-8 (byte " + std::to_string(bad + 1) + ")";
    const std::string text = fullText.size() > 80 ? fullText.substr(0, 77) + "..." : fullText;
    const std::size_t eq = fullText.find('=');
    std::vector<PathStep> steps;
    if (eq == std::string::npos || !parsePath(fullText.substr(0, eq), steps))
        return "--set " + text + ": expected PATH=VALUE";
    if (steps.size() > std::size_t(json::kMaxDepth))
        return "--set " + text + ": the path is deeper than " + std::to_string(json::kMaxDepth) + " levels";
    const std::string valueText = fullText.substr(eq + 1);
    const std::string depth = json::depthError(valueText, int(steps.size()));
    if (!depth.empty()) return "--set " + text + ": value: " + depth;
    Json value;
    if (std::string parseError; !json::parse(valueText, value, parseError)) {
        if (std::string broken = brokenJson(valueText, parseError); !broken.empty()) return "--set " + text + ": value: " + broken;
        value = valueText;
    }

    Json* node = &root;
    std::string path;
    for (const PathStep& step : steps) {
        if (!step.key.empty()) {
            if (node->is_null()) *node = Json::object();
            if (!node->is_object())
                return "--set " + text + ": " + (path.empty() ? "the scene" : path) + " is not an object";
            path = join(path, step.key);
            node = &(*node)[step.key];
        } else {
            // A scene without "objects" has its default, the empty list (SPEC 5).
            const bool emptyObjects = node->is_null() && path == "objects";
            if (!node->is_array() && !emptyObjects) return "--set " + text + ": " + path + " is not an array";
            if (step.index >= node->size())
                return "--set " + text + ": " + index(path, step.index) + ": index past the end (" + path +
                       " has " + std::to_string(node->size()) + ")";
            path = index(path, step.index);
            node = &(*node)[step.index];
        }
    }
    *node = std::move(value);
    return "";
}


}  // namespace texview::detail
