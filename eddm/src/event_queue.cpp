#include "granflow/eddm/event_queue.hpp"

#include <algorithm>
#include <cstdint>

namespace granflow::eddm {

void HeapSorter::reset(DiskRecord*, std::size_t n) {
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

void CalendarSorter::reset(DiskRecord* rec, std::size_t n) {
  rec_ = rec;
  size_ = static_cast<std::uint32_t>(n);
  for (std::uint32_t d = 0; d < size_; ++d) {
    rec[d].event.time = kNever;
    rec[d].calendar = {kIdle, kNil, kNil};
  }
  head_.assign(std::max<std::size_t>(16, 2 * n), kNil);
  overflow_ = kNil;
  tree_.clear();
  current_ = 0;
  built_ = false;
}

void CalendarSorter::update(DiskRecord* rec, std::uint32_t disk, double time) {
  rec_ = rec;
  if (!built_) {
    rec[disk].event.time = time;
    return;
  }
  // remove() reads the node only (where the disk is, its neighbours), never a time.
  remove(disk);
  rec[disk].event.time = time;
  insert(disk);
}

std::uint32_t CalendarSorter::top(DiskRecord* rec) {
  rec_ = rec;
  if (!built_) build();
  while (tree_.empty()) {
    if (current_ + 1 < head_.size()) {
      std::uint32_t& head = head_[++current_];
      for (std::uint32_t d = head; d != kNil;) {
        const std::uint32_t next = node(d).next;
        tree_push(d);
        d = next;
      }
      head = kNil;
    } else if (overflow_ != kNil) {
      start_year();
    } else {
      return 0;  // nothing scheduled: every time is kNever
    }
  }
  return tree_[0];
}

void CalendarSorter::build() {
  built_ = true;
  for (std::uint32_t d = 0; d < size_; ++d)
    if (time(d) != kNever) link(overflow_, d, kOverflow);
  if (overflow_ != kNil) start_year();
}

void CalendarSorter::start_year() {
  // Every scheduled time is in the overflow list now (the tree and the buckets are empty).
  // The year starts at the earliest; the bucket width is set from their lookaheads: half of
  // them lie within the median lookahead, so w = 4 median / count puts about two in a bucket.
  // (The median, not the mean: a few times far ahead must not widen the buckets.)
  lookahead_.clear();
  double earliest = kNever;
  for (std::uint32_t d = overflow_; d != kNil; d = node(d).next) {
    earliest = std::min(earliest, time(d));
    lookahead_.push_back(time(d));
  }
  const auto middle = lookahead_.begin() + static_cast<std::ptrdiff_t>(lookahead_.size() / 2);
  std::nth_element(lookahead_.begin(), middle, lookahead_.end());
  const double median = *middle - earliest;
  if (median > 0.0) width_ = 4.0 * median / static_cast<double>(lookahead_.size());
  base_ = earliest;
  current_ = 0;
  std::uint32_t d = overflow_;
  overflow_ = kNil;
  while (d != kNil) {
    const std::uint32_t next = node(d).next;
    node(d).where = kIdle;
    insert(d);
    d = next;
  }
}

void CalendarSorter::insert(std::uint32_t disk) {
  CalendarNode& nd = node(disk);
  const double t = time(disk);
  if (t == kNever) {
    nd.where = kIdle;
    return;
  }
  const double q = (t - base_) / width_;  // monotone in the time
  if (q < static_cast<double>(current_) + 1.0)
    tree_push(disk);
  else if (q < static_cast<double>(head_.size())) {
    // Pushed to the front of its bucket's list, singly linked: the front disk's node is not
    // touched (a bucket holds about two disks, so removal walks it instead).
    const auto b = static_cast<std::uint32_t>(q);
    nd.where = b;
    nd.next = head_[b];
    head_[b] = disk;
  } else {
    link(overflow_, disk, kOverflow);
  }
}

void CalendarSorter::remove(std::uint32_t disk) {
  const std::uint32_t w = node(disk).where;
  if (w == kTree)
    tree_remove(disk);
  else if (w == kOverflow)
    unlink(overflow_, disk);
  else if (w != kIdle) {
    std::uint32_t* at = &head_[w];  // the bucket's list, singly linked
    while (*at != disk) at = &node(*at).next;
    *at = node(disk).next;
  }
  node(disk).where = kIdle;
}

void CalendarSorter::link(std::uint32_t& head, std::uint32_t disk, std::uint32_t where) {
  CalendarNode& nd = node(disk);
  nd.where = where;
  nd.prev = kNil;
  nd.next = head;
  if (head != kNil) node(head).prev = disk;
  head = disk;
}

void CalendarSorter::unlink(std::uint32_t& head, std::uint32_t disk) {
  const CalendarNode& nd = node(disk);
  if (nd.prev != kNil)
    node(nd.prev).next = nd.next;
  else
    head = nd.next;
  if (nd.next != kNil) node(nd.next).prev = nd.prev;
}

void CalendarSorter::tree_push(std::uint32_t disk) {
  node(disk).where = kTree;
  tree_.push_back(disk);
  node(disk).prev = static_cast<std::uint32_t>(tree_.size() - 1);
  sift_up(node(disk).prev);
}

void CalendarSorter::tree_remove(std::uint32_t disk) {
  const std::uint32_t at = node(disk).prev;
  const std::uint32_t last = tree_.back();
  tree_.pop_back();
  if (last == disk) return;
  place(at, last);
  sift_up(at);
  sift_down(node(last).prev);
}

void CalendarSorter::sift_up(std::uint32_t at) {
  const std::uint32_t d = tree_[at];
  while (at > 0) {
    const std::uint32_t parent = (at - 1) / 2;
    if (!before(d, tree_[parent])) break;
    place(at, tree_[parent]);
    at = parent;
  }
  place(at, d);
}

void CalendarSorter::sift_down(std::uint32_t at) {
  const std::uint32_t d = tree_[at];
  const auto size = static_cast<std::uint32_t>(tree_.size());
  for (;;) {
    std::uint32_t child = 2 * at + 1;
    if (child >= size) break;
    if (child + 1 < size && before(tree_[child + 1], tree_[child])) ++child;
    if (!before(tree_[child], d)) break;
    place(at, tree_[child]);
    at = child;
  }
  place(at, d);
}

std::uint32_t LinearSorter::top(DiskRecord*) const {
  std::uint32_t best = 0;
  for (std::uint32_t k = 1; k < time_.size(); ++k)
    if (time_[k] < time_[best]) best = k;
  return best;
}

}  // namespace granflow::eddm
