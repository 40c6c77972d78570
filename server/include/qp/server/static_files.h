#pragma once
// Static files of the web editor, served only from under one folder.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace qp::server {

/// The file a decoded URL path names under `root`, or nullopt when it does not name a regular
/// file there: any `..` or other dot segment (hidden files), a backslash or NUL, or a symlink
/// leading out of `root` is refused. A path naming a folder maps to its index.html.
std::optional<std::filesystem::path> resolve_static(const std::filesystem::path& root,
                                                    std::string_view url_path);

/// The Content-Type for a file name by extension (.html, .js, .mjs, .css, .svg, .png, .json,
/// .ico, .txt, .map, .wasm); application/octet-stream otherwise.
std::string content_type_for(const std::filesystem::path& file);

}  // namespace qp::server
