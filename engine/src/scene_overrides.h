#pragma once
// The --set overrides of SPEC §6: "PATH=VALUE" applied to the parsed document before it is read.
#include "json_read.h"

#include <string>

namespace texview::detail {

// PATH like objects[2].material.kd; VALUE taken as JSON when it parses as JSON, else as a string.
// Returns "" or the reason, as one line ("--set TEXT: ...", TEXT cut to 80 characters).
std::string applyOverride(json::Json& root, const std::string& text);

}  // namespace texview::detail
