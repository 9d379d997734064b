// Output helpers shared by the subcommands.
#pragma once

#include "aerotune/tune/tune_options.hpp"

#include <string>

namespace aerotune::cli {

// Writes `content` to `path` atomically: a temporary file in the same
// directory, flushed, then renamed over the target. On failure the target is
// untouched and an InputError names the path. "-" writes to stdout.
void write_file_atomically(const std::string& path, const std::string& content);

// Before a long run: InputError "path: cannot write the <what>: directory D
// does not exist" when `path`'s directory is missing ("" and "-" pass).
void check_output_directory(const std::string& path, const std::string& what);

// --backend NAME into `backend` ("" leaves it); InputError with did-you-mean.
void parse_backend_flag(const std::string& name, TuneBackend* backend);

// Shortest decimal text that reads back to exactly `value` ("inf", "-inf",
// "nan" for non-finite values; callers decide whether those may be printed).
std::string format_exact(double value);

}  // namespace aerotune::cli
