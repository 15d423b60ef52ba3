#include "cli_util.h"

#include <iostream>

namespace eyeinhand::cli {

void AddFormatOption(CLI::App& sub, std::string* format) {
  *format = "text";
  sub.add_option("--format", *format, "Output format on stdout")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  Outputs().Stage(path, content);
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

}  // namespace eyeinhand::cli
