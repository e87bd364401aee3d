#pragma once
// `texview study`: the coursework's §4 experiment (SPEC §7 scenes, engine and optionally GL).
#include <string>
#include <vector>

namespace texview::app {

// Returns the exit status.
int runStudy(int frames, int threads, const std::string& csvPath, const std::vector<int>& counts, bool gl);

}  // namespace texview::app
