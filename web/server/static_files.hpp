#pragma once
// The page's files: a request target is mapped into the page folder and nowhere else.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace mcrsim::web {

// The file under `root` that the HTTP request target names ("/" is index.html), or nothing when the target
// is not a plain path inside `root`: percent-decoded, a "." or ".." segment, a backslash, a NUL, a path that
// leaves the folder through a link, or a file that does not exist.
std::optional<std::filesystem::path> resolve_static_file(const std::filesystem::path& root, std::string_view target);

// Content-Type of a file by its extension.
std::string content_type(const std::filesystem::path& file);

}  // namespace mcrsim::web
