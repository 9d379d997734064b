#include "cli/output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune::cli {

namespace {

std::string reason() { return std::strerror(errno); }

// Every byte of `content` to the open descriptor; false on a short write.
bool write_all(int fd, const std::string& content) {
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    written += static_cast<std::size_t>(n);
  }
  return true;
}

// Where writing `path` lands: the file itself, or the file a symbolic link
// (or a chain of them) names, so that the link is kept and its target
// replaced.
std::filesystem::path landing(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(p, ec);
    if (ec || !fs::is_symlink(st)) return p;
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) return p;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  throw InputError(fmt::format("{}: too many levels of symbolic links", path));
}

// A temporary file beside `target`, written and flushed; its name.
std::string write_temporary(const std::string& path, const std::filesystem::path& target,
                            const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmpXXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    throw OutputError(fmt::format("{}: cannot create a temporary file in '{}': {}", path,
                                  dir.string(), reason()));
  }
  // mkstemp creates 0600; give the result the usual permissions under the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  bool ok = ::fchmod(fd, 0666 & ~mask) == 0 && write_all(fd, content) && ::fsync(fd) == 0;
  const std::string why = ok ? std::string() : reason();
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    std::error_code ec;
    fs::remove(tmpl, ec);
    throw OutputError(fmt::format("{}: cannot write file: {}", path, why.empty() ? reason() : why));
  }
  return tmpl;
}

}  // namespace

void write_to_stdout(const std::string& content) {
  if (std::fwrite(content.data(), 1, content.size(), stdout) != content.size() ||
      std::fflush(stdout) != 0) {
    throw OutputError(fmt::format("cannot write to standard output: {}", reason()));
  }
}

void write_file_atomically(const std::string& path, const std::string& content) {
  write_files_atomically({{path, content}});
}

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  namespace fs = std::filesystem;
  struct Pending {
    std::string path, temporary;
    fs::path target;
  };
  std::vector<Pending> pending;
  const auto discard = [&pending] {
    for (const Pending& p : pending) {
      std::error_code ec;
      fs::remove(p.temporary, ec);
    }
  };
  try {
    for (const auto& [path, content] : files) {
      if (path == "-") {
        write_to_stdout(content);
        continue;
      }
      const fs::path target = landing(path);
      std::error_code ec;
      const fs::file_status st = fs::status(target, ec);
      if (fs::is_directory(st)) throw InputError(fmt::format("{}: is a directory", path));
      if (fs::exists(st) && !fs::is_regular_file(st)) {
        // A device or a FIFO (/dev/stdout, /dev/null, a pipe): written
        // through, not replaced.
        const int fd = ::open(target.c_str(), O_WRONLY);
        if (fd < 0) throw OutputError(fmt::format("{}: cannot open: {}", path, reason()));
        const bool ok = write_all(fd, content);
        const std::string why = ok ? std::string() : reason();
        if (::close(fd) != 0 || !ok) {
          throw OutputError(fmt::format("{}: cannot write: {}", path, why.empty() ? reason() : why));
        }
        continue;
      }
      pending.push_back({path, write_temporary(path, target, content), target});
    }
    // Every file written: now each rename, back to back.
    for (const Pending& p : pending) {
      std::error_code ec;
      fs::rename(p.temporary, p.target, ec);
      if (ec) throw OutputError(fmt::format("{}: cannot replace the file: {}", p.path, ec.message()));
    }
  } catch (...) {
    discard();
    throw;
  }
}

std::string format_exact(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{}", value);  // fmt prints the shortest round-trip form
}

void check_output_directory(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  if (path.empty() || path == "-") return;
  const fs::path target = landing(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) {
    throw InputError(fmt::format("{}: cannot write the {}: it is a directory", path, what));
  }
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw InputError(fmt::format("{}: cannot write the {}: directory {} does not exist", path, what,
                                 parent.string()));
  }
  if (!fs::exists(target, ec) && ::access(parent.c_str(), W_OK) != 0) {
    throw InputError(fmt::format("{}: cannot write the {} in {}: {}", path, what, parent.string(),
                                 reason()));
  }
}

void parse_backend_flag(const std::string& name, TuneBackend* backend) {
  if (!name.empty() && !parse_tune_backend(name, backend)) {
    throw InputError(fmt::format("--backend: unknown backend '{}'{} (nlopt or ipopt)", name,
                                 did_you_mean(name, tune_backend_names())));
  }
}

}  // namespace aerotune::cli
