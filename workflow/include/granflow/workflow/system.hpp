#pragma once
/// \file system.hpp
/// The workflow's side effects behind narrow interfaces, so that the graph, the scan and the
/// runner can be tested with fakes (tests/test_workflow_*.cpp); the real implementations are
/// RealFileSystem and PosixProcessRunner.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace granflow::workflow {

/// Size and modification time of a file.
struct FileStat {
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
};

class FileSystem {
 public:
  virtual ~FileSystem() = default;
  virtual bool exists(const std::string& path) const = 0;
  virtual std::optional<FileStat> stat(const std::string& path) const = 0;
  virtual std::string read(const std::string& path) const = 0;  ///< throws InputError
  virtual void write_atomic(const std::string& path, const std::string& content) = 0;
  virtual void make_dirs(const std::string& path) = 0;
  virtual void rename(const std::string& from, const std::string& to) = 0;
  virtual void remove_all(const std::string& path) = 0;
  virtual std::vector<std::string> list(const std::string& dir) const = 0;  ///< names, sorted
  virtual std::string hash(const std::string& path) const = 0;              ///< SHA-256 hex
};

class RealFileSystem : public FileSystem {
 public:
  bool exists(const std::string& path) const override;
  std::optional<FileStat> stat(const std::string& path) const override;
  std::string read(const std::string& path) const override;
  void write_atomic(const std::string& path, const std::string& content) override;
  void make_dirs(const std::string& path) override;
  void rename(const std::string& from, const std::string& to) override;
  void remove_all(const std::string& path) override;
  std::vector<std::string> list(const std::string& dir) const override;
  std::string hash(const std::string& path) const override;
};

/// Starts and reaps child processes.
class ProcessRunner {
 public:
  virtual ~ProcessRunner() = default;
  /// Starts argv with stdout and stderr appended to \a log; returns a handle.
  virtual int start(const std::vector<std::string>& argv, const std::string& log) = 0;
  /// Waits for one started process to end; returns {handle, exit status (128 + signal if killed)}.
  virtual std::pair<int, int> wait_any() = 0;
  /// Like wait_any, but returns nothing if no process ended within \a milliseconds.
  virtual std::optional<std::pair<int, int>> poll(int milliseconds) = 0;
};

class PosixProcessRunner : public ProcessRunner {
 public:
  int start(const std::vector<std::string>& argv, const std::string& log) override;
  std::pair<int, int> wait_any() override;
  std::optional<std::pair<int, int>> poll(int milliseconds) override;
};

// PosixProcessRunner, run_command and run_in_directory start their processes with one
// fork and exec (system.cpp): no shell, stdin from /dev/null, exit status 128 + signal if
// killed and 127 if it could not be started (the reason on its stderr).

/// What a command printed, and its exit status.
struct CommandResult {
  int status = 0;   ///< exit code, 128 + signal if killed, 127 if it could not be started
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};
/// Runs \a argv (argv[0] looked up on PATH) and waits for it, capturing its output (the
/// Slurm commands). Throws RunError if it cannot be started at all (no pipe, no fork).
CommandResult run_command(const std::vector<std::string>& argv);
/// Runs \a argv (argv[0] looked up on PATH) in the working directory \a dir with stdout and
/// stderr discarded; waits for it. Returns its exit status.
int run_in_directory(const std::vector<std::string>& argv, const std::string& dir);
/// True when \a program is an executable file in a directory of PATH.
bool on_path(const std::string& program);

/// CPU time (user + system) of this process, and of the calling thread, in seconds: what
/// a task or a benchmark costs whatever else the machine runs (clock_gettime).
double process_cpu_seconds();
double thread_cpu_seconds();

/// Path of the running executable (for launching `granflow task`).
std::string self_executable();
/// This machine's host name.
std::string host_name();
/// Wall-clock time as ISO 8601 UTC.
std::string now_iso8601();

}  // namespace granflow::workflow
