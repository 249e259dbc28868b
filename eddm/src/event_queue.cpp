#include "granflow/eddm/event_queue.hpp"

#include <algorithm>
#include <cstdint>

namespace granflow::eddm {

void HeapSorter::reset(std::size_t n) {
  storage_.assign(n + 4, Node{kNever, 0});
  // Align node 1 (the root's first child) to 64 bytes: 16-byte nodes, so skip 0..3 nodes.
  const auto address = reinterpret_cast<std::uintptr_t>(storage_.data() + 1);
  offset_ = ((64 - address % 64) % 64) / sizeof(Node);
  size_ = static_cast<std::uint32_t>(n);
  Node* heap_ = storage_.data() + offset_;
  where_.resize(n);
  for (std::uint32_t k = 0; k < size_; ++k) {
    heap_[k] = {kNever, k};
    where_[k] = k;
  }
}

void HeapSorter::sift_up(std::uint32_t at) {
  Node* heap_ = storage_.data() + offset_;
  const Node node = heap_[at];
  while (at > 0) {
    const std::uint32_t parent = (at - 1) / kArity;
    if (!before(node, heap_[parent])) break;
    heap_[at] = heap_[parent];
    where_[heap_[at].disk] = at;
    at = parent;
  }
  heap_[at] = node;
  where_[node.disk] = at;
}

void HeapSorter::sift_down(std::uint32_t at) {
  Node* heap_ = storage_.data() + offset_;
  const Node node = heap_[at];
  for (;;) {
    const std::uint32_t first = kArity * at + 1;
    if (first >= size_) break;
    const std::uint32_t last = std::min(first + kArity, size_);
    std::uint32_t child = first;
    for (std::uint32_t c = first + 1; c < last; ++c)
      if (before(heap_[c], heap_[child])) child = c;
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
