// Finds a layout file (protocols/<kind>/<name>.json) by name or path. Tried in order:
//   1. `name_or_path` itself, if it names a file (contains '/' or ends in ".json");
//   2. $IMUCAL_PROTOCOLS_DIR/<kind>/<name>.json (an override for tests and development);
//   3. ${datadir}/imucal/protocols/<kind>/<name>.json (installed);
//   4. the source tree's protocols/<kind>/<name>.json (a build run in place).
// Throws ConfigError listing the places tried. kind: "hid" or "can".
#pragma once

#include <string>

#include <filesystem>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace imucal {
class OptionReader;
}  // namespace imucal

namespace imucal::protocol {

std::filesystem::path find_layout_file(std::string_view kind, std::string_view name_or_path);

// Reads and parses a JSON file; throws ConfigError("PATH: ...") naming the file and line.
nlohmann::json read_json_file(const std::filesystem::path& path);

// The keys every layout file starts with: "name" (required), "description", and the
// documentation-only "source", "body_frame" and "notes".
void read_layout_identity(OptionReader& reader, std::string& name, std::string& description);

}  // namespace imucal::protocol
