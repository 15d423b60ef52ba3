// Shared helpers of the CLI commands: output format, atomic file output.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "command.h"

namespace eyeinhand::cli {

// --format text|json
void AddFormatOption(CLI::App& sub, std::string* format);

// Writes `content` to `path` atomically (temporary file in the same folder, then rename), so that a
// failure never leaves a partial file. Throws CommandError(kExitBadInput) if the folder is not
// writable.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Removes a previous output file (so a failed run leaves no stale result); only a regular file is
// removed (never a folder); a missing file is ignored.
void RemoveStaleOutput(const std::string& path);

// Prints JSON to stdout (2-space indent, trailing newline).
void PrintJson(const nlohmann::json& j);

}  // namespace eyeinhand::cli
