// Shared helpers of the CLI commands: output format, guarded atomic file output, messages.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "command.h"
#include "eyeinhand/util/error.h"
#include "output_guard.h"

namespace eyeinhand::cli {

// --format text|json
void AddFormatOption(CLI::App& sub, std::string* format);

// Writes `content` to `path` through the run's output guard (output_guard.h): refused when `path`
// is an input; a fsynced temporary in the same folder, renamed onto `path` only when the command
// succeeds, so a failure or a kill never leaves a partial file nor touches a previous one. Throws
// CommandError(kExitBadInput) when the folder is missing or not writable or the disk is full.
void WriteFileAtomically(const std::string& path, const std::string& content);

// Prints JSON to stdout (2-space indent, trailing newline).
void PrintJson(const nlohmann::json& j);

}  // namespace eyeinhand::cli
