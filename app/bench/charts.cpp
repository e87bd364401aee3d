#include "charts.h"

#include <texview/fileio.h>
#include <texview/scene.h>

#include <cstdlib>
#include <string>

namespace texview::app {

std::string gnuplotQuoted(const std::string& text) {
    std::string out = "'";
    for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
    return out + "'";
}

std::string runGnuplot(const std::string& scriptPath, const std::string& script) {
    if (std::string err = writeFileAtomic(scriptPath, script.data(), script.size()); !err.empty()) return err;
    std::string shellQuoted = "'";
    for (char c : scriptPath) shellQuoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    const std::string command = "gnuplot " + shellQuoted + "' 2>&1";
    const int status = std::system(command.c_str());
    if (status != 0)
        return scriptPath + ": gnuplot failed (status " + std::to_string(status) +
               "; is gnuplot-nox installed? tools/setup.sh installs it)";
    return "";
}

}  // namespace texview::app
