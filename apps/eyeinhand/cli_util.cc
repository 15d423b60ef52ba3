#include "cli_util.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

namespace eyeinhand::cli {

void AddFormatOption(CLI::App& sub, std::string* format) {
  *format = "text";
  sub.add_option("--format", *format, "Output format on stdout")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" + std::to_string(rd()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw CommandError{kExitBadInput, path + ": cannot write output file"};
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw CommandError{kExitBadInput, path + ": write failed"};
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw CommandError{kExitBadInput, path + ": cannot write output file"};
  }
}

void RemoveStaleOutput(const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) std::filesystem::remove(path, ec);
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

}  // namespace eyeinhand::cli
