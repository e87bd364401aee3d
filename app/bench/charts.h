#pragma once
// PNG charts of the study through gnuplot (installed by tools/setup.sh as gnuplot-nox): the
// data and the script are written beside the chart, so a chart can be re-made or restyled by hand.
#include <string>

namespace texview::app {

// Writes `script` to SCRIPT_PATH and runs gnuplot on it. Returns "" or why it failed.
std::string runGnuplot(const std::string& scriptPath, const std::string& script);

// A string safe inside a gnuplot single-quoted string.
std::string gnuplotQuoted(const std::string& text);

}  // namespace texview::app
