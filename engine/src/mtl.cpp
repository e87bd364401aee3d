#include "mtl.h"

#include <texview/fileio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace texview::mtl {

namespace fs = std::filesystem;

namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits off the next blank-separated token of `rest`.
std::string token(const std::string& line, std::size_t& at) {
    while (at < line.size() && blank(line[at])) ++at;
    const std::size_t b = at;
    while (at < line.size() && !blank(line[at])) ++at;
    return line.substr(b, at - b);
}

bool number(const std::string& t, float& out) {
    if (t.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || !std::isfinite(v)) return false;
    out = float(v);
    return std::isfinite(out);
}

// Up to three numbers (MTL's "r [g b]": g and b repeat r when absent, as the MTL spec says).
int numbers(const std::string& line, std::size_t& at, float out[3]) {
    int n = 0;
    while (n < 3) {
        std::size_t probe = at;
        float v = 0;
        if (!number(token(line, probe), v)) break;
        out[n++] = v;
        at = probe;
    }
    for (int k = n; k < 3 && n > 0; ++k) out[k] = out[0];
    return n;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool regular(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
}

// `name` in `dir` with its letter case ignored, or "" (at most this many entries are looked at,
// so a folder such as /tmp costs little).
constexpr int kMaxFolderEntries = 20000;
std::string caseBlind(const fs::path& dir, const std::string& name) {
    std::error_code ec;
    fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, fs::directory_options::skip_permission_denied, ec);
    if (ec) return "";
    const std::string want = lower(name);
    int seen = 0;
    for (const fs::directory_iterator end; it != end && seen < kMaxFolderEntries; it.increment(ec), ++seen) {
        if (ec) return "";
        if (lower(it->path().filename().string()) == want && regular(it->path()))
            return (dir.empty() ? it->path().filename() : dir / it->path().filename()).string();
    }
    return "";
}

}  // namespace

std::string trimmed(const std::string& s) {
    std::size_t b = 0, e = s.size();
    while (b < e && blank(s[b])) ++b;
    while (e > b && blank(s[e - 1])) --e;
    return s.substr(b, e - b);
}

std::string findFile(const std::string& written, const std::vector<std::string>& dirs, bool& asWritten) {
    asWritten = false;
    std::string name = trimmed(written);
    if (name.empty()) return "";
    std::replace(name.begin(), name.end(), '\\', '/');
    // As written. Anything there (a folder, a FIFO too) resolves, so that reading it says what it is.
    const auto there = [](const fs::path& p) {
        std::error_code ec;
        return fs::exists(fs::symlink_status(p, ec));
    };
    const fs::path given(name);
    // "e:/dev/x.png" is absolute on the machine that wrote it, relative here: its base name is looked for.
    const bool drive = name.size() >= 2 && std::isalpha(static_cast<unsigned char>(name[0])) && name[1] == ':';
    if (!drive) {
        if (given.is_absolute()) {
            if (there(given)) return asWritten = true, given.string();
        } else {
            for (const std::string& d : dirs) {
                const fs::path p = d.empty() ? given : fs::path(d) / given;
                if (there(p)) return asWritten = true, p.string();
            }
        }
    }
    const std::string base = given.filename().string();
    if (base.empty() || base == "." || base == "..") return "";
    for (const std::string& d : dirs) {
        const fs::path p = d.empty() ? fs::path(base) : fs::path(d) / base;
        if (regular(p)) return p.string();
    }
    for (const std::string& d : dirs)
        if (std::string found = caseBlind(d, base); !found.empty()) return found;
    return "";
}

namespace {

// A map line's options (MTL spec, "texture map options") and then its file name, spaces and all.
struct MapLine {
    std::string file;
    glm::vec2 scale{1, 1}, offset{0, 0};
    float bm = 1;             // -bm, where the map takes it
    std::string notApplied;   // the other options, as written
};

MapLine readMapLine(const std::string& line, std::size_t& p, bool takesBm) {
    MapLine out;
    float v[3] = {0, 0, 0};
    for (;;) {
        std::size_t probe = p;
        const std::string opt = token(line, probe);
        if (opt.size() < 2 || opt[0] != '-' || std::isdigit(static_cast<unsigned char>(opt[1]))) break;
        p = probe;
        if (opt == "-s" || opt == "-o") {
            const int n = numbers(line, p, v);
            if (n == 1) v[1] = opt == "-s" ? v[0] : 0;  // "-o u" leaves v at 0; "-s s" scales both
            if (n > 0) (opt == "-s" ? out.scale : out.offset) = glm::vec2(v[0], v[1]);
            continue;
        }
        if (opt == "-bm" && takesBm) {
            std::size_t q = p;
            if (number(token(line, q), v[0]) && std::isfinite(v[0]) && v[0] >= 0) {
                out.bm = std::min(v[0], 1e4f);
                p = q;
                continue;
            }
        }
        const char* one[] = {"-bm", "-boost", "-texres", "-imfchan", "-type", "-blendu", "-blendv", "-clamp",
                             "-cc", "-colorspace"};
        std::string args;
        if (opt == "-t") {
            numbers(line, p, v);
            args = " ...";
        } else if (opt == "-mm") {
            args = " " + token(line, p);
            args += " " + token(line, p);
        } else if (std::find_if(std::begin(one), std::end(one), [&](const char* o) { return opt == o; }) != std::end(one)) {
            args = " " + token(line, p);
        }
        out.notApplied += (out.notApplied.empty() ? "" : ", ") + opt + args;
    }
    out.file = trimmed(line.substr(std::min(p, line.size())));
    return out;
}

}  // namespace

void parseLibrary(const std::string& text, const std::string& label, Library& lib, std::vector<std::string>& warnings) {
    std::size_t at = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 byte-order mark
    std::uint32_t lineNo = 0;
    constexpr std::size_t kIgnored = ~std::size_t(0);
    std::size_t m = kIgnored;       // the material the lines describe
    Material ignored;               // lines before any newmtl, or of a name defined before
    while (at < text.size()) {
        ++lineNo;
        std::size_t eol = text.find('\n', at);
        if (eol == std::string::npos) eol = text.size();
        const std::string line = text.substr(at, eol - at);
        at = eol + 1;
        std::size_t p = 0;
        const std::string key = token(line, p);
        if (key.empty() || key[0] == '#') continue;
        const auto where = [&] { return label + ":" + std::to_string(lineNo) + ": "; };
        if (key == "newmtl") {
            const std::string name = trimmed(line.substr(p));
            if (lib.byName.count(name)) {
                m = kIgnored;  // tinyobjloader's rule, kept: the first definition of a name wins
                continue;
            }
            Material fresh;
            fresh.name = name;
            fresh.file = label;
            fresh.line = lineNo;
            lib.byName.emplace(name, lib.materials.size());
            lib.materials.push_back(std::move(fresh));
            m = lib.materials.size() - 1;
            continue;
        }
        Material& cur = m == kIgnored ? ignored : lib.materials[m];
        float v[3] = {0, 0, 0};
        if (key == "Kd") {
            if (numbers(line, p, v) > 0) cur.kd = {v[0], v[1], v[2]}, cur.hasKd = true;
        } else if (key == "Ks") {
            if (numbers(line, p, v) > 0) cur.ks = {v[0], v[1], v[2]};
        } else if (key == "Ns") {
            if (number(token(line, p), v[0])) cur.ns = v[0], cur.hasNs = true;
        } else if (key == "illum") {
            if (number(token(line, p), v[0]) && v[0] >= 0 && v[0] <= 10 && v[0] == std::floor(v[0])) cur.illum = int(v[0]);
        } else if (key == "map_Kd") {
            const MapLine map = readMapLine(line, p, false);
            cur.mapKd = map.file;
            cur.mapKdLine = lineNo;
            cur.mapScale = map.scale;
            cur.mapOffset = map.offset;
            if (!cur.hasKd) cur.kd = glm::vec3(0.6f);  // tinyobjloader's, kept: a map_Kd without Kd
            if (!map.notApplied.empty() && &cur != &ignored)
                warnings.push_back(where() + "map_Kd options not applied: " + oneLine(map.notApplied));
        } else if (key == "norm" || key == "map_Bump" || key == "map_bump" || key == "bump" || key == "disp") {
            // The maps of SPEC §8. Their -s and -o are the colour map's (one texture.scale and
            // offset reads them all), so they are not applied on their own.
            const MapLine map = readMapLine(line, p, key != "disp");
            const bool isNorm = key == "norm", isDisp = key == "disp";
            (isNorm ? cur.norm : isDisp ? cur.disp : cur.bump) = map.file;
            (isNorm ? cur.normLine : isDisp ? cur.dispLine : cur.bumpLine) = lineNo;
            if (isNorm) cur.normBm = map.bm;
            else if (!isDisp) cur.bumpBm = map.bm;
            std::string notApplied = map.notApplied;
            if (map.scale != glm::vec2(1, 1) || map.offset != glm::vec2(0, 0))
                notApplied = std::string("-s/-o (the maps share map_Kd's)") + (notApplied.empty() ? "" : ", ") + notApplied;
            if (!notApplied.empty() && &cur != &ignored)
                warnings.push_back(where() + key + " options not applied: " + oneLine(notApplied));
        }
        // Ka, Ke, d, Tr, Ni, the other maps: not drawn (SPEC §3 has one colour, one highlight).
    }
}

std::string readLibrary(const std::string& written, std::uint32_t objLine, const std::string& objLabel,
                        const std::string& dir, Library& lib, std::vector<std::string>& warnings) {
    const std::string at = objLabel + ":" + std::to_string(objLine) + ": ";
    // The whole rest of the line names one file (tools write spaces unescaped); failing that, each
    // blank-separated name one (the OBJ spec's list).
    bool asWritten = false;
    std::vector<std::string> names;
    if (!findFile(written, {dir}, asWritten).empty()) {
        names.push_back(trimmed(written));
    } else {
        std::size_t p = 0;
        for (std::string t = token(written, p); !t.empty(); t = token(written, p)) names.push_back(t);
    }
    for (const std::string& name : names) {
        const std::string found = findFile(name, {dir}, asWritten);
        if (found.empty()) {
            warnings.push_back(at + "material library " + oneLine(name) + " not found in " + (dir.empty() ? "." : dir) + "/");
            continue;
        }
        if (std::find(lib.files.begin(), lib.files.end(), found) != lib.files.end()) continue;
        if (!asWritten)
            warnings.push_back(at + "material library " + oneLine(name) + " not found as written; using " + oneLine(found));
        std::string text;
        if (std::string e = readFileBytes(found, text, kMaxMtlFileBytes); !e.empty())
            return at + "material library " + oneLine(name) + ": " + e;
        lib.files.push_back(found);
        parseLibrary(text, found, lib, warnings);
    }
    return "";
}

}  // namespace texview::mtl
