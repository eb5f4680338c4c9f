// Whole-file reads and atomic writes (temporary name, then rename), and sets of outputs written
// all or none. docs/LIMITS.md lists what is refused.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/limits.hpp"

namespace anyrig {

/// The bytes of a regular file of at most `max_bytes`. Throws InputError naming the path when
/// it is missing or unreadable, a folder, not a regular file (a character device such as
/// /dev/zero, a FIFO, a socket: refused without reading, and a FIFO without waiting for a
/// writer) or larger than `max_bytes`.
std::string read_file(const std::filesystem::path& path, std::int64_t max_bytes = limits::kMaxInputBytes);

/// `bytes` in base64 (RFC 4648, padded), as data URIs carry them.
std::string base64(std::string_view bytes);

/// Writes `data` to a temporary file `.NAME.tmp-PID-N` beside `path`, then renames it over
/// `path`. Replaces only a regular file: a target that is a folder, a device, a FIFO or a
/// socket is refused (InputError naming it), and a symbolic link is followed to the regular
/// file it names, which is replaced while the link stays (a dangling link, or one to anything
/// else, is refused). Temporaries left beside the target by runs that were killed (their PID
/// no longer running, the file untouched for a minute) are removed first.
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

/// The outputs of one command, written all or none. The constructor checks every path before
/// the work (each folder exists and is writable, each target absent or a regular file or a
/// link to one, no path given twice); stage() writes one output to its temporary; commit()
/// renames them all over their targets at the end. A set destroyed before commit() (the work
/// failed) removes its temporaries and leaves every target as it was.
class OutputSet {
 public:
  /// Empty paths (outputs not asked for) are skipped. Throws InputError naming the first bad one.
  explicit OutputSet(const std::vector<std::filesystem::path>& paths);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Writes `data` to the temporary of `path`, one of the paths given (an empty path: nothing).
  void stage(const std::filesystem::path& path, std::string_view data);
  /// Checks the targets again, then renames every staged temporary over its target, in the
  /// order the paths were given.
  void commit();

 private:
  struct Output {
    std::filesystem::path given, target, temporary;
    bool staged = false;
  };
  std::vector<Output> outputs_;
  bool committed_ = false;
};

/// The .bvh files named by each argument: a file as itself, a folder by its .bvh files
/// (recursively, sorted by path). Throws InputError for a missing path or a folder with none.
std::vector<std::filesystem::path> list_bvh_files(const std::vector<std::string>& args);

/// The same for files ending in any of `extensions` (lower case, with the dot: ".glb"; matched
/// in any case).
std::vector<std::filesystem::path> list_files(const std::vector<std::string>& args,
                                              const std::vector<std::string>& extensions);

}  // namespace anyrig
