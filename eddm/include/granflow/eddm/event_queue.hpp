#pragma once
/// \file event_queue.hpp
/// The future event list: one predicted event per disk, sorted by time, with cheap
/// invalidation by per-disk event counters. Three sorters, one tie rule: a calendar queue
/// (O(1) per event), a binary heap (O(log N)) and a linear scan (the reference, DynamO's
/// ReferenceFEL).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/eddm/kinematics.hpp"

namespace granflow::eddm {

enum class EventKind : std::uint8_t {
  kNone,       ///< nothing predicted (time kNever)
  kCollision,  ///< contact with disk `partner`
  kCrossing,   ///< the disk enters the next cell of the scheduler's grid (direction `partner`)
  kWrap,       ///< the disk is moved by one period (direction `partner`)
};

/// Directions of crossings and wraps: +x, -x, +y, -y.
enum Direction : std::uint32_t { kPlusX = 0, kMinusX = 1, kPlusY = 2, kMinusY = 3 };

/// One predicted event of a disk (its owner).
struct Event {
  double time = kNever;              ///< local time of the event, in 1/gamma_w
  std::uint32_t partner = 0;         ///< collision: the other disk; crossing, wrap: a Direction
  std::uint32_t partner_events = 0;  ///< collision: the partner's event count at prediction
  EventKind kind = EventKind::kNone;
};

/// Indexed d-ary min-heap (d = kArity) over one time per disk; ties go to the lower disk
/// index. update() is O(log N). Siblings start on a cache line; d = 4 (a shallower tree) was
/// measured no faster than d = 2 up to N = 65536.
class HeapSorter {
 public:
  void reset(std::size_t n);
  void update(std::uint32_t disk, double time) {
    const std::uint32_t at = where_[disk];
    Node* heap = storage_.data() + offset_;
    const double old = heap[at].time;
    heap[at].time = time;
    if (time < old)
      sift_up(at);
    else
      sift_down(at);
  }
  std::uint32_t top() const { return storage_[offset_].disk; }

 private:
  struct alignas(16) Node {
    double time;
    std::uint32_t disk;
  };
  static bool before(const Node& a, const Node& b) {
    return a.time < b.time || (a.time == b.time && a.disk < b.disk);
  }
  void sift_up(std::uint32_t at);
  void sift_down(std::uint32_t at);
  static constexpr std::uint32_t kArity = 2;
  // Node k's children are d k + 1 .. d k + d; node 1 sits on a 64-byte boundary.
  std::vector<Node> storage_;
  std::size_t offset_ = 0;  // of node 0 in storage_ (an offset, so copies stay valid)
  std::uint32_t size_ = 0;
  std::vector<std::uint32_t> where_;
};

/// Calendar queue (Paul 2007, J. Comput. Phys. 221, 615, "A complexity O(1) priority queue
/// for event driven molecular dynamics simulations"; DynamO's bounded priority queue): the
/// time axis from `base` is cut into buckets of width w, a "year" of nb buckets; a disk's time
/// goes into the unsorted list of its bucket, into an overflow list if it lies beyond the
/// year, or nowhere if it is kNever. Only the current bucket is sorted, in a small indexed
/// binary heap (the tree). update() and top() are O(1) on average, and touch a bucket head
/// and the disk's own node instead of log2 N heap levels spread over memory.
///
/// Exactness: every time whose bucket index floor((t - base) / w) is at most the current
/// one is in the tree, every other time is in a later bucket or beyond. t -> (t - base) / w
/// is monotone in floating point, so a later bucket holds only later times, and top() is the
/// exact minimum by (time, disk): the same tie rule as HeapSorter, so the event sequence does
/// not depend on the sorter. w and nb only change speed: at each new year (and at the first
/// top() after reset()) w is set to about two events per bucket from the lookaheads of the
/// scheduled times, so a sudden drop of the event rate costs one year of empty buckets, a
/// sudden rise a larger tree until the year ends; nb = 2 N.
class CalendarSorter {
 public:
  void reset(std::size_t n);
  void update(std::uint32_t disk, double time);
  std::uint32_t top();

 private:
  static constexpr std::uint32_t kNil = 0xffffffffu;
  // Where a disk's time is: a bucket index < nb, or one of these.
  static constexpr std::uint32_t kTree = 0xfffffffeu, kOverflow = 0xfffffffdu, kIdle = 0xfffffffcu;
  struct Node {
    double time = kNever;
    std::uint32_t where = kIdle;             // a bucket, kTree, kOverflow or kIdle
    std::uint32_t next = kNil, prev = kNil;  // in the bucket or overflow list
    std::uint32_t pos = 0;                   // in the tree
  };
  bool before(std::uint32_t a, std::uint32_t b) const {
    return node_[a].time < node_[b].time || (node_[a].time == node_[b].time && a < b);
  }
  void insert(std::uint32_t disk);
  void remove(std::uint32_t disk);
  void link(std::uint32_t& head, std::uint32_t disk, std::uint32_t where);
  void unlink(std::uint32_t& head, std::uint32_t disk);
  void tree_push(std::uint32_t disk);
  void tree_remove(std::uint32_t disk);
  void sift_up(std::uint32_t at);
  void sift_down(std::uint32_t at);
  void place(std::uint32_t at, std::uint32_t disk) {
    tree_[at] = disk;
    node_[disk].pos = at;
  }
  void start_year();  // overflow -> a new year from its earliest time
  void build();       // the first top() after reset()

  std::vector<Node> node_;
  std::vector<std::uint32_t> head_;  // bucket lists
  std::uint32_t overflow_ = kNil;
  std::vector<std::uint32_t> tree_;
  double base_ = 0.0, width_ = 1.0;  // in 1/gamma_w
  std::uint32_t current_ = 0;        // bucket of the tree
  bool built_ = false;
  std::vector<double> lookahead_;  // scratch of start_year()
};

/// The reference sorter: times in a plain array, the earliest found by a linear scan
/// (same tie rule as HeapSorter). O(N) per query; slow and obviously correct.
class LinearSorter {
 public:
  void reset(std::size_t n) { time_.assign(n, kNever); }
  void update(std::uint32_t disk, double time) { time_[disk] = time; }
  std::uint32_t top() const;

 private:
  std::vector<double> time_;
};

/// The event list. Contract (DynamO FEL.hpp, made explicit):
///   - each disk owns exactly one event, its earliest predicted one; schedule() replaces it;
///   - invalidate(i) makes every event that involves disk i stale: it bumps i's event count,
///     and a collision event remembers the partner's count at prediction, so stale(e) is a
///     comparison. The owner's own event is always fresh, because the owner is re-predicted
///     (schedule()) whenever it changes;
///   - next() is the owner of the earliest event; a stale one is discarded by the caller,
///     which re-predicts its owner. For any pair, the earlier of the two owners' events is
///     no later than the pair's next contact, so the earliest fresh event is the next event.
template <class Sorter>
class EventList {
 public:
  void reset(std::size_t n) {
    events_.assign(n, Event{});
    count_.assign(n, 0);
    sorter_.reset(n);
  }
  void schedule(std::uint32_t disk, const Event& e) {
    events_[disk] = e;
    sorter_.update(disk, e.time);
  }
  std::uint32_t next() { return sorter_.top(); }
  const Event& event(std::uint32_t disk) const { return events_[disk]; }
  void invalidate(std::uint32_t disk) { ++count_[disk]; }
  std::uint32_t count(std::uint32_t disk) const { return count_[disk]; }
  bool stale(const Event& e) const {
    return e.kind == EventKind::kCollision && count_[e.partner] != e.partner_events;
  }

 private:
  std::vector<Event> events_;
  std::vector<std::uint32_t> count_;
  Sorter sorter_;
};

}  // namespace granflow::eddm
