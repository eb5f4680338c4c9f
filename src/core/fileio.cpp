// Whole-file reads, atomic writes (temporary file in the same folder, then rename), output sets
// committed all or none, and the expansion of command-line paths into .bvh file lists.
#include "core/fileio.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>

#include "core/error.hpp"

namespace anyrig {
namespace fs = std::filesystem;

namespace {

std::string errno_text(int err) { return std::strerror(err); }

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// What a file that is not a regular one is, for messages.
std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

std::string too_large(std::int64_t size, std::int64_t max_bytes) {
  return "is " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
         " anyrig reads from one file (docs/LIMITS.md)";
}

}  // namespace

std::string read_file(const fs::path& path, std::int64_t max_bytes) {
  const std::string name = path.string();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(name, 0, "is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw InputError(name, 0, "is " + kind_of(st.st_mode) + ", not a regular file: anyrig reads only regular files");
  // O_NONBLOCK: should the path have become a FIFO since, opening it does not wait for a writer.
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (f.fd < 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
  if (::fstat(f.fd, &st) != 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(name, 0, "is " + kind_of(st.st_mode) + ", not a regular file: anyrig reads only regular files");
  if (st.st_size > max_bytes) throw InputError(name, 0, too_large(st.st_size, max_bytes));
  // Read straight into a string of the file's size, then on in chunks in case it grew (up to
  // the limit) or its size is not known (some /proc files).
  std::string data(static_cast<std::size_t>(std::max<off_t>(st.st_size, 0)), '\0');
  std::size_t got = 0;
  while (got < data.size()) {
    ssize_t n = ::read(f.fd, data.data() + got, data.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  data.resize(got);
  char buf[1 << 16];
  for (;;) {
    ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
    if (n == 0) break;
    data.append(buf, static_cast<std::size_t>(n));
    if (static_cast<std::int64_t>(data.size()) > max_bytes)
      throw InputError(name, 0, too_large(static_cast<std::int64_t>(data.size()), max_bytes));
  }
  return data;
}

namespace {

constexpr const char* kTmpMark = ".tmp-";
constexpr std::time_t kStaleSeconds = 60;

// Whether `name` is one of anyrig's temporaries (".NAME.tmp-PID-N") of a process that no longer
// runs (a run killed while writing), untouched for kStaleSeconds.
bool stale_temporary(const fs::path& dir, const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return false;
  const std::size_t mark = name.rfind(kTmpMark);
  if (mark == std::string::npos || mark < 2) return false;
  const std::string tail = name.substr(mark + std::strlen(kTmpMark));
  const std::size_t dash = tail.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 == tail.size()) return false;
  if (!std::all_of(tail.begin(), tail.begin() + dash, [](unsigned char c) { return std::isdigit(c); }) ||
      !std::all_of(tail.begin() + dash + 1, tail.end(), [](unsigned char c) { return std::isdigit(c); }) || dash > 9)
    return false;
  const pid_t pid = static_cast<pid_t>(std::stol(tail.substr(0, dash)));
  if (pid <= 0 || pid == ::getpid()) return false;
  if (::kill(pid, 0) == 0 || errno != ESRCH) return false;  // running (or not ours to ask about)
  struct stat st {};
  if (::lstat((dir / name).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  return std::time(nullptr) - st.st_mtime >= kStaleSeconds;
}

// Removes the stale temporaries in `dir`, once per folder and process (listing a folder for
// every write would make many writes into one large folder quadratic).
void remove_stale_temporaries(const fs::path& dir) {
  static std::mutex mutex;
  static std::set<std::string> done;
  std::error_code ec;
  const fs::path key = fs::absolute(dir, ec);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!done.insert(key.string()).second) return;
  }
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (stale_temporary(dir, name)) ::unlink((dir / name).c_str());
  }
}

void check_file_name(const fs::path& path) {
  if (path.empty()) throw InputError("(empty path)", 0, "cannot write: no file name given");
  const std::string base = path.filename().string();
  if (base.empty() || base == "." || base == "..") throw InputError(path.string(), 0, "cannot write: not a file name");
}

// The file that writing `path` replaces (or creates): `path` itself where it is absent or a
// regular file, the regular file a symbolic link names. Throws InputError naming `path`
// for anything else, or for a folder that is missing or not writable.
fs::path output_target(const fs::path& path) {
  check_file_name(path);
  const std::string name = path.string();
  fs::path target = path;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode)) {
      if (::stat(path.c_str(), &st) != 0)
        throw InputError(name, 0, "cannot write: is a symbolic link to nothing (" + errno_text(errno) + ")");
      if (!S_ISREG(st.st_mode))
        throw InputError(name, 0, "cannot write: is a symbolic link to " + kind_of(st.st_mode) +
                                      ": anyrig replaces only regular files");
      std::error_code ec;
      target = fs::canonical(path, ec);
      if (ec) throw InputError(name, 0, "cannot write: " + ec.message());
    } else if (!S_ISREG(st.st_mode)) {
      throw InputError(name, 0, "cannot write: is " + kind_of(st.st_mode) + ": anyrig replaces only regular files");
    }
  } else if (errno != ENOENT) {
    throw InputError(name, 0, "cannot write: " + errno_text(errno));
  }
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw InputError(name, 0, "cannot write: folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(name, 0, "cannot write: folder '" + dir.string() + "' is not writable (" + errno_text(errno) + ")");
  return target;
}

// Writes `data` to a new temporary beside `target` and syncs it; returns its path. Errors name
// `given` (the path the user gave).
fs::path write_temporary(const fs::path& given, const fs::path& target, std::string_view data) {
  static std::atomic<unsigned> counter{0};
  const std::string name = given.string();
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  remove_stale_temporaries(dir);
  std::string tmp_name = ".";
  tmp_name.append(target.filename().string()).append(kTmpMark).append(std::to_string(::getpid()));
  tmp_name.append("-").append(std::to_string(counter++));
  const fs::path tmp = dir / tmp_name;
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw InputError(name, 0, "cannot write: " + errno_text(errno));
  auto fail = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw InputError(name, 0, "cannot write: " + errno_text(err));
  };
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) fail(errno);
  if (::close(fd) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(name, 0, "cannot write: " + errno_text(err));
  }
  return tmp;
}

void rename_over(const fs::path& given, const fs::path& tmp, const fs::path& target) {
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(given.string(), 0, "cannot write: " + errno_text(err));
  }
}

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view data) {
  const fs::path target = output_target(path);
  rename_over(path, write_temporary(path, target, data), target);
}

OutputSet::OutputSet(const std::vector<fs::path>& paths) {
  for (const fs::path& p : paths) {
    if (p.empty()) continue;
    Output o;
    o.given = p;
    o.target = output_target(p);
    std::error_code ec;
    const fs::path key = fs::weakly_canonical(o.target, ec);
    for (const Output& other : outputs_)
      if (fs::weakly_canonical(other.target, ec) == key)
        throw InputError(p.string(), 0, "cannot write: the same file as the output '" + other.given.string() + "'");
    outputs_.push_back(std::move(o));
  }
}

OutputSet::~OutputSet() {
  if (committed_) return;
  for (const Output& o : outputs_)
    if (o.staged) ::unlink(o.temporary.c_str());
}

void OutputSet::stage(const fs::path& path, std::string_view data) {
  if (path.empty()) return;
  for (Output& o : outputs_)
    if (o.given == path) {
      if (o.staged) ::unlink(o.temporary.c_str());
      o.staged = false;
      o.temporary = write_temporary(o.given, o.target, data);
      o.staged = true;
      return;
    }
  throw std::logic_error("OutputSet::stage: '" + path.string() + "' is not one of the outputs checked");
}

void OutputSet::commit() {
  for (const Output& o : outputs_)
    if (o.staged && output_target(o.given) != o.target)
      throw InputError(o.given.string(), 0, "cannot write: the file changed during the run");
  for (Output& o : outputs_)
    if (o.staged) {
      o.staged = false;
      rename_over(o.given, o.temporary, o.target);
    }
  committed_ = true;
}

namespace {
bool has_extension(const fs::path& p, const std::vector<std::string>& extensions) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}
}  // namespace

std::string base64(std::string_view in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t a = static_cast<unsigned char>(in[i]);
    const std::uint32_t b = i + 1 < in.size() ? static_cast<unsigned char>(in[i + 1]) : 0;
    const std::uint32_t c = i + 2 < in.size() ? static_cast<unsigned char>(in[i + 2]) : 0;
    const std::uint32_t v = (a << 16) | (b << 8) | c;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

std::vector<fs::path> list_bvh_files(const std::vector<std::string>& args) { return list_files(args, {".bvh"}); }

std::vector<fs::path> list_files(const std::vector<std::string>& args, const std::vector<std::string>& extensions) {
  std::vector<fs::path> out;
  for (const std::string& arg : args) {
    fs::path p(arg);
    std::error_code ec;
    fs::file_status st = fs::status(p, ec);
    if (ec || !fs::exists(st)) throw InputError(arg, 0, "no such file or folder");
    if (!fs::is_directory(st)) {
      out.push_back(p);
      continue;
    }
    std::vector<fs::path> found;
    try {
      for (auto it = fs::recursive_directory_iterator(p, fs::directory_options::skip_permission_denied);
           it != fs::recursive_directory_iterator(); ++it) {
        std::error_code e2;
        if (it->is_regular_file(e2) && has_extension(it->path(), extensions)) found.push_back(it->path());
      }
    } catch (const fs::filesystem_error& e) {
      throw InputError(arg, 0, std::string("cannot list folder: ") + e.code().message());
    }
    if (found.empty()) {
      std::string names;
      for (std::size_t i = 0; i < extensions.size(); ++i)
        names += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
      throw InputError(arg, 0, "folder has no " + names + " files");
    }
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

}  // namespace anyrig
