#pragma once
#include <string>

namespace granflow {

/// Writes `content` to `path` so that `path` is either absent/old or complete: the bytes go
/// to a temporary file beside it (`path.tmp.PID`), are flushed to disk, then renamed over
/// `path`. Throws InputError naming the path on failure, and leaves no temporary behind.
void write_file_atomic(const std::string& path, const std::string& content);

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string read_file(const std::string& path);

}  // namespace granflow
