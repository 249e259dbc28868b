#pragma once
#include <functional>

namespace granflow {

/// Called now and then with the fraction of the run done (0..1); every long run of either
/// engine and of the cross-check takes one.
using ProgressFn = std::function<void(double fraction)>;

}  // namespace granflow
