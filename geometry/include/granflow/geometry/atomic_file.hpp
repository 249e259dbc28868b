#pragma once
#include <string>

namespace granflow {

/// Writes `content` to `path` so that `path` is either absent/old or complete: the bytes go
/// to a temporary file beside it (`path.tmp.PID`), are flushed to disk, then renamed over
/// `path`. Throws InputError naming the path on failure, and leaves no temporary behind.
void write_file_atomic(const std::string& path, const std::string& content);

/// A file written piece by piece that appears under its name only when complete: the
/// pieces go to `path.tmp.PID`; commit() flushes it to disk and renames it; a writer
/// destroyed without commit() removes the temporary.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(const std::string& path);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();
  void append(const std::string& text);
  void commit();

 private:
  std::string path_, tmp_;
  int fd_ = -1;
};

/// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string read_file(const std::string& path);

}  // namespace granflow
