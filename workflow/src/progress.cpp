#include "granflow/workflow/progress.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>

#include "granflow/geometry/exact_text.hpp"

namespace granflow::workflow {

std::optional<double> Eta::update(double seconds, double fraction) {
  if (!first_ || fraction < first_->second) first_ = {seconds, fraction};
  const auto [t0, f0] = *first_;
  if (!(fraction > f0)) return std::nullopt;
  return (seconds - t0) * (1.0 - fraction) / (fraction - f0);
}

ProgressFn progress_file(const std::string& dir, FileSystem& fs) {
  struct State {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), file{},
                                          log = start;
    Eta eta;
  };
  auto s = std::make_shared<State>();
  return [dir, &fs, s](double f) {
    const auto now = std::chrono::steady_clock::now();
    const double el = std::chrono::duration<double>(now - s->start).count();
    const std::optional<double> left = s->eta.update(el, f);
    if (now - s->log >= std::chrono::seconds(60) && f > 0.0 && f < 1.0) {
      s->log = now;
      if (left)
        std::fprintf(stderr, "progress: %.1f %% after %.0f s, ETA %.0f s\n", 100.0 * f, el, *left);
      else
        std::fprintf(stderr, "progress: %.1f %% after %.0f s\n", 100.0 * f, el);
      std::fflush(stderr);
    }
    if (f < 1.0 && now - s->file < std::chrono::seconds(1)) return;
    s->file = now;
    fs.write_atomic(dir + "/progress", exact_text(f) + "\n");
  };
}

std::optional<double> read_progress(const std::string& dir, const FileSystem& fs) {
  try {
    return std::stod(fs.read(dir + "/progress"));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace granflow::workflow
