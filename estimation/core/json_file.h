// JSON files: reading turns a missing file or malformed JSON (including numbers that overflow a double)
// into an InputError naming the file; writing is atomic (core/atomic_file.h), indented, newline-terminated.
#pragma once

#include <filesystem>
#include <ostream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida {

// A key given twice in one object is refused too: JSON parsers keep one of them silently (nlohmann the
// last), so a user's earlier setting would be lost without a word.
inline nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadWholeFile(path);
  std::vector<std::set<std::string>> keys;  // per open object
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end && !keys.empty()) keys.pop_back();
    if (event == Event::key && !keys.empty() && !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty()) {
      duplicate = parsed.get<std::string>();
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::exception& e) {
    throw InputError({path.string(), 0, ""}, std::string("malformed JSON: ") + e.what());
  }
  if (!duplicate.empty()) throw InputError({path.string(), 0, duplicate}, "key given twice in one object");
  return j;
}

inline void WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& j, int indent = 2) {
  const std::string text = j.dump(indent) + '\n';
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace aida
