#include "granflow/workflow/system.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <thread>

#include "granflow/geometry/atomic_file.hpp"
#include "granflow/geometry/error.hpp"
#include "granflow/workflow/sha256.hpp"

namespace granflow::workflow {
namespace fs = std::filesystem;

bool RealFileSystem::exists(const std::string& path) const { return fs::exists(path); }

std::optional<FileStat> RealFileSystem::stat(const std::string& path) const {
  struct ::stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileStat{static_cast<std::uint64_t>(st.st_size),
                  static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

std::string RealFileSystem::read(const std::string& path) const { return read_file(path); }

void RealFileSystem::write_atomic(const std::string& path, const std::string& content) {
  write_file_atomic(path, content);
}

void RealFileSystem::make_dirs(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw InputError("cannot create directory '" + path + "': " + ec.message());
}

void RealFileSystem::rename(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw InputError("cannot rename '" + from + "' to '" + to + "': " + std::strerror(errno));
}

void RealFileSystem::remove_all(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) throw InputError("cannot remove '" + path + "': " + ec.message());
}

std::vector<std::string> RealFileSystem::list(const std::string& dir) const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string RealFileSystem::hash(const std::string& path) const { return sha256_file(path); }

// ---------------------------------------------------------------------------------------
// Processes: one fork and exec for the task processes, the commands whose output is kept
// (Slurm's) and those whose output is not (gnuplot).

namespace {

/// What a child gets between fork and exec; stdin is always /dev/null.
struct ChildSetup {
  int out = -1;                  ///< becomes its stdout (-1: ours)
  int err = -1;                  ///< becomes its stderr (-1: ours)
  const char* dir = nullptr;     ///< its working directory (nullptr: ours)
  bool search_path = true;       ///< argv[0] looked up on PATH (execvp), else a path (execv)
  bool die_with_parent = false;  ///< SIGTERM when this process dies, however it dies
};

/// The one fork and exec of granflow. The descriptors of \a s stay the caller's to close
/// (open them O_CLOEXEC: dup2 clears the flag on the child's 1 and 2 only). A child that
/// cannot change directory or exec says why on its stderr and exits 127. Returns the pid,
/// or -1 with errno set when fork fails.
pid_t start_child(const std::vector<std::string>& argv, const ChildSetup& s) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (s.die_with_parent) {
    // If the parent is already gone, the signal was missed: stop now.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
  }
  if (s.out >= 0) ::dup2(s.out, 1);
  if (s.err >= 0) ::dup2(s.err, 2);
  const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (null >= 0) ::dup2(null, 0);
  const char* failed = args[0];
  if (s.dir && ::chdir(s.dir) != 0) {
    failed = s.dir;
  } else if (s.search_path) {
    ::execvp(args[0], args.data());
  } else {
    ::execv(args[0], args.data());
  }
  // No allocation between fork and exec (the parent may have threads): the message in parts.
  const char* why = std::strerror(errno);
  for (const char* part : {failed, ": ", why, "\n"}) {
    [[maybe_unused]] const ssize_t n = ::write(2, part, std::strlen(part));
  }
  ::_exit(127);
}

int exit_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

/// Waits for the child \a pid; its exit status (127 if it cannot be waited for).
int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return exit_status(status);
}

}  // namespace

int PosixProcessRunner::start(const std::vector<std::string>& argv, const std::string& log) {
  // A task dies with its make, however make dies (kill -9 included): no orphan keeps
  // writing into a partial directory that the next make will use.
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  ChildSetup setup;
  setup.out = setup.err = fd;  // if the log cannot be opened, the task writes to ours
  setup.search_path = false;
  setup.die_with_parent = true;
  const pid_t pid = start_child(argv, setup);
  const int fork_errno = errno;
  if (fd >= 0) ::close(fd);
  if (pid < 0)
    throw RunError(std::string("cannot start a task process: ") + std::strerror(fork_errno));
  return static_cast<int>(pid);
}

std::pair<int, int> PosixProcessRunner::wait_any() {
  int status = 0;
  pid_t pid;
  do {
    pid = ::waitpid(-1, &status, 0);
  } while (pid < 0 && errno == EINTR);
  if (pid < 0) throw RunError(std::string("waiting for task processes: ") + std::strerror(errno));
  return {static_cast<int>(pid), exit_status(status)};
}

std::optional<std::pair<int, int>> PosixProcessRunner::poll(int milliseconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(milliseconds);
  for (;;) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) return std::make_pair(static_cast<int>(pid), exit_status(status));
    if (std::chrono::steady_clock::now() >= until) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

CommandResult run_command(const std::vector<std::string>& argv) {
  if (argv.empty()) return {127, "", ""};
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0)
    throw RunError(std::string("pipe: ") + std::strerror(errno));
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw RunError(std::string("pipe: ") + std::strerror(errno));
  }
  ChildSetup setup;
  setup.out = out_pipe[1];
  setup.err = err_pipe[1];
  const pid_t pid = start_child(argv, setup);
  const int fork_errno = errno;
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (pid < 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    throw RunError("cannot start " + argv[0] + ": " + std::strerror(fork_errno));
  }
  CommandResult c;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&c.out, &c.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  c.status = wait_for(pid);
  return c;
}

int run_in_directory(const std::vector<std::string>& argv, const std::string& dir) {
  if (argv.empty()) return 127;
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null < 0) return 127;
  ChildSetup setup;
  setup.out = setup.err = null;
  setup.dir = dir.c_str();
  const pid_t pid = start_child(argv, setup);
  ::close(null);
  return pid < 0 ? 127 : wait_for(pid);
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string d = end > start ? dirs.substr(start, end - start) : ".";
    if (::access((d + "/" + program).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

std::string self_executable() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("granflow") : p.string();
}

std::string host_name() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

namespace {
double cpu_clock(clockid_t id) {
  timespec ts{};
  if (::clock_gettime(id, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

double process_cpu_seconds() { return cpu_clock(CLOCK_PROCESS_CPUTIME_ID); }
double thread_cpu_seconds() { return cpu_clock(CLOCK_THREAD_CPUTIME_ID); }

std::string now_iso8601() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace granflow::workflow
