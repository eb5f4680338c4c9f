// Whole-file reads and atomic writes (temporary name, then rename).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace anyrig {

/// The bytes of a file; throws InputError naming the path when it is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

/// `bytes` in base64 (RFC 4648, padded), as data URIs carry them.
std::string base64(std::string_view bytes);

/// Writes `data` to a temporary file beside `path`, then renames it over `path`.
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

/// The .bvh files named by each argument: a file as itself, a folder by its .bvh files
/// (recursively, sorted by path). Throws InputError for a missing path or a folder with none.
std::vector<std::filesystem::path> list_bvh_files(const std::vector<std::string>& args);

/// The same for files ending in any of `extensions` (lower case, with the dot: ".glb"; matched
/// in any case).
std::vector<std::filesystem::path> list_files(const std::vector<std::string>& args,
                                              const std::vector<std::string>& extensions);

}  // namespace anyrig
