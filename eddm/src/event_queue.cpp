#include "granflow/eddm/event_queue.hpp"

namespace granflow::eddm {

void HeapSorter::reset(std::size_t n) {
  heap_.resize(n);
  where_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    heap_[k] = {kNever, static_cast<std::uint32_t>(k)};
    where_[k] = static_cast<std::uint32_t>(k);
  }
}

void HeapSorter::sift_up(std::uint32_t at) {
  const Node node = heap_[at];
  while (at > 0) {
    const std::uint32_t parent = (at - 1) / 2;
    if (!before(node, heap_[parent])) break;
    heap_[at] = heap_[parent];
    where_[heap_[at].disk] = at;
    at = parent;
  }
  heap_[at] = node;
  where_[node.disk] = at;
}

void HeapSorter::sift_down(std::uint32_t at) {
  const Node node = heap_[at];
  const auto n = static_cast<std::uint32_t>(heap_.size());
  for (;;) {
    std::uint32_t child = 2 * at + 1;
    if (child >= n) break;
    if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
    if (!before(heap_[child], node)) break;
    heap_[at] = heap_[child];
    where_[heap_[at].disk] = at;
    at = child;
  }
  heap_[at] = node;
  where_[node.disk] = at;
}

std::uint32_t LinearSorter::top() const {
  std::uint32_t best = 0;
  for (std::uint32_t k = 1; k < time_.size(); ++k)
    if (time_[k] < time_[best]) best = k;
  return best;
}

}  // namespace granflow::eddm
