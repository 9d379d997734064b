#include "aerotune/io/text_file.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "aerotune/core/error.hpp"

namespace aerotune {

std::string read_text_file(const std::string& path, const std::string& what,
                           std::size_t max_bytes) {
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("{}: cannot read the {}: {}", path, what, why));
  };
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) fail(std::strerror(errno));
  if (S_ISDIR(info.st_mode)) fail("it is a directory");
  if (!S_ISREG(info.st_mode)) {
    fail("it is not a regular file (a device, a pipe or a socket): give a file");
  }
  if (static_cast<std::size_t>(info.st_size) > max_bytes) {
    fail(fmt::format("it is {} bytes; input files over {} MiB are refused", info.st_size,
                     max_bytes >> 20));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail("a read error");
  std::string bytes = text.str();
  if (bytes.size() > max_bytes) fail(fmt::format("it holds more than {} MiB", max_bytes >> 20));
  return bytes;
}

std::string resolve_beside(const std::string& file, const std::string& relative) {
  namespace fs = std::filesystem;
  const fs::path p(relative);
  if (p.is_absolute()) return p.string();
  return (fs::path(file).parent_path() / p).lexically_normal().string();
}

}  // namespace aerotune
