#include "service/host_env.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "io/file_io.hpp"

namespace ldst::service {
namespace {

std::string_view Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

bool IsName(std::string_view name) {
  if (name.empty() || (name[0] >= '0' && name[0] <= '9')) return false;
  for (const char c : name) {
    const bool ok =
        (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

Result<EnvironmentAssignments> ParseEnvironmentFile(std::string_view text,
                                                    std::string_view source) {
  EnvironmentAssignments out;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const auto end = text.find('\n');
    const std::string_view raw = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    ++line_no;
    const std::string_view line = Trim(raw);
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    const auto eq = line.find('=');
    const std::string_view name = eq == std::string_view::npos ? line : Trim(line.substr(0, eq));
    if (eq == std::string_view::npos || !IsName(name)) {
      return InvalidArgument(std::string(source) + ":" + std::to_string(line_no) +
                             ": not KEY=VALUE: " + std::string(line));
    }
    std::string_view value = Trim(line.substr(eq + 1));
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
        value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    out.emplace_back(std::string(name), std::string(value));
  }
  return out;
}

Result<HostEnvironment> LoadHostEnvironment(const std::string& path) {
  HostEnvironment loaded;
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return loaded;
  auto text = io::ReadTextFile(path, 1 << 20);
  if (!text.ok()) return text.status();
  auto assignments = ParseEnvironmentFile(*text, path);
  if (!assignments.ok()) return assignments.status();
  loaded.found = true;
  for (const auto& [name, value] : *assignments) {
    // A name the file assigns twice: the later line wins, as for systemd.
    const bool set_by_file =
        std::find(loaded.set.begin(), loaded.set.end(), name) != loaded.set.end();
    if (!set_by_file && std::getenv(name.c_str()) != nullptr) {
      if (std::find(loaded.kept.begin(), loaded.kept.end(), name) == loaded.kept.end()) {
        loaded.kept.push_back(name);
      }
      continue;
    }
    ::setenv(name.c_str(), value.c_str(), 1);
    if (!set_by_file) loaded.set.push_back(name);
  }
  return loaded;
}

}  // namespace ldst::service
