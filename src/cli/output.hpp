// Output helpers shared by the subcommands.
#pragma once

#include "aerotune/tune/tune_options.hpp"

#include <string>
#include <utility>
#include <vector>

namespace aerotune::cli {

// Writes `content` to `path` atomically: a temporary file in the same
// directory, flushed, then renamed over the target, so that the target is
// either the old file or the new one. A symbolic link is kept: the file it
// names is replaced. A device or a FIFO (/dev/stdout, /dev/null, a pipe) is
// written through, never replaced. "-" writes to stdout. On failure the
// target is untouched and an OutputError gives the path and the system's
// reason (an InputError for a directory).
void write_file_atomically(const std::string& path, const std::string& content);
// Several files as a set: every one written to its temporary first, then the
// renames back to back, so that a failure before them leaves every target
// as it was.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);
// OutputError "cannot write to standard output: reason" when the write or
// the flush fails (a full disk, a closed pipe).
void write_to_stdout(const std::string& content);

// Before a long run: InputError "path: cannot write the <what>: ..." when
// `path` is a directory, its directory is missing, or a new file cannot be
// created there ("" and "-" pass).
void check_output_directory(const std::string& path, const std::string& what);

// --backend NAME into `backend` ("" leaves it); InputError with did-you-mean.
void parse_backend_flag(const std::string& name, TuneBackend* backend);

// Shortest decimal text that reads back to exactly `value` ("inf", "-inf",
// "nan" for non-finite values; callers decide whether those may be printed).
std::string format_exact(double value);

}  // namespace aerotune::cli
