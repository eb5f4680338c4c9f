// Whole-file reads, atomic writes (temporary file in the same folder, then rename) and the
// expansion of command-line paths into .bvh file lists.
#include "core/fileio.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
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

}  // namespace

std::string read_file(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(name, 0, "is a folder, not a file");
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (f.fd < 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw InputError(name, 0, "cannot read: " + errno_text(errno));
  // Read straight into a string of the file's size, then on in chunks in case it grew or
  // its size is not known (pipes, /proc files).
  std::string data(S_ISREG(st.st_mode) && st.st_size > 0 ? static_cast<std::size_t>(st.st_size) : 0, '\0');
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
  }
  return data;
}

void write_file_atomic(const fs::path& path, std::string_view data) {
  const std::string name = path.string();
  if (path.empty()) throw InputError("(empty path)", 0, "cannot write: no file name given");
  static std::atomic<unsigned> counter{0};
  fs::path dir = path.parent_path();
  std::string base = path.filename().string();
  if (base.empty() || base == "." || base == "..") throw InputError(name, 0, "cannot write: not a file name");
  fs::path tmp = (dir.empty() ? fs::path(".") : dir) /
                 ("." + base + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    int err = errno;
    std::error_code ec;
    if (!dir.empty() && !fs::is_directory(dir, ec))
      throw InputError(name, 0, "cannot write: folder '" + dir.string() + "' does not exist");
    throw InputError(name, 0, "cannot write: " + errno_text(err));
  }
  auto fail = [&](const std::string& what) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw InputError(name, 0, "cannot write: " + what);
  };
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno_text(errno));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) fail(errno_text(errno));
  if (::close(fd) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(name, 0, "cannot write: " + errno_text(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw InputError(name, 0, "cannot write: " + errno_text(err));
  }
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
