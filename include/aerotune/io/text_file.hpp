// Reading an input file whole, the one way every reader does it: only a
// regular file is read (a device such as /dev/zero would be read until
// memory runs out, a FIFO would block), up to a size cap, and a failure says
// why (the system's reason). Errors are InputError "path: cannot read the
// <what>: <why>".
#pragma once

#include <cstddef>
#include <string>

namespace aerotune {

// Input files above this are refused (bytes): far above any model, spec or
// flight record a user would hand the engine.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{256} << 20;

// The bytes of the regular file at `path`; `what` names it in messages
// ("spec file", "model file", ...).
std::string read_text_file(const std::string& path, const std::string& what,
                           std::size_t max_bytes = kMaxInputFileBytes);

// `relative` as a path beside `file` (a path inside a spec or model file
// is relative to that file); an absolute path as given.
std::string resolve_beside(const std::string& file, const std::string& relative);

}  // namespace aerotune
