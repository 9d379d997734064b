#include "cli/output.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune::cli {

void write_file_atomically(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::fwrite(content.data(), 1, content.size(), stdout);
    std::fflush(stdout);
    return;
  }
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmpXXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw InputError(fmt::format("{}: cannot create a temporary file in '{}'", path, dir.string()));
  // mkstemp creates 0600; give the result the usual permissions under the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  bool ok = ::fchmod(fd, 0666 & ~mask) == 0;
  std::size_t written = 0;
  while (ok && written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n <= 0) ok = false; else written += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  std::error_code ec;
  if (ok) fs::rename(tmpl, target, ec);
  if (!ok || ec) {
    fs::remove(tmpl, ec);
    throw InputError(fmt::format("{}: cannot write file", path));
  }
}

std::string format_exact(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{}", value);  // fmt prints the shortest round-trip form
}

void check_output_directory(const std::string& path, const std::string& what) {
  if (path.empty() || path == "-") return;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw InputError(fmt::format("{}: cannot write the {}: directory {} does not exist", path, what,
                                 parent.string()));
  }
}

void parse_backend_flag(const std::string& name, TuneBackend* backend) {
  if (!name.empty() && !parse_tune_backend(name, backend)) {
    throw InputError(fmt::format("--backend: unknown backend '{}'{} (nlopt or ipopt)", name,
                                 did_you_mean(name, tune_backend_names())));
  }
}

}  // namespace aerotune::cli
