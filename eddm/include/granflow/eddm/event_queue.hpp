#pragma once
/// \file event_queue.hpp
/// The future event list: one predicted event per disk, sorted by time, with cheap
/// invalidation by per-disk event counters. Three sorters, one tie rule: a calendar queue
/// (O(1) per event), a binary heap (O(log N)) and a linear scan (the reference, DynamO's
/// ReferenceFEL). The event list keeps each disk's event and event count, and the calendar its
/// node, in the disk's record (disk_record.hpp: the record of one disk is two cache lines for
/// everything an event touches of it), so their calls take the records; the heap and the
/// linear scan keep their own arrays and ignore them.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granflow/eddm/disk_record.hpp"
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
  void reset(DiskRecord*, std::size_t n);
  void update(DiskRecord*, std::uint32_t disk, double time) {
    const std::uint32_t at = where_[disk];
    Node* heap = storage_.data() + offset_;
    const double old = heap[at].time;
    heap[at].time = time;
    if (time < old)
      sift_up(at);
    else
      sift_down(at);
  }
  std::uint32_t top(DiskRecord*) const { return storage_[offset_].disk; }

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
///
/// Storage: a disk's node (CalendarNode: where its time is, its list neighbours or its tree
/// position) is in its record, and the time it is sorted by is the record's event.time, which
/// update() stores (the event list has stored the same): an update touches the disk's own
/// record line, which the event has touched already, instead of a node array of its own.
/// Every public call takes the records of disks 0 .. n - 1 (the same ones each time, or their
/// copies: the calendar keeps no pointer to them between calls).
class CalendarSorter {
 public:
  void reset(DiskRecord* rec, std::size_t n);
  void update(DiskRecord* rec, std::uint32_t disk, double time);
  std::uint32_t top(DiskRecord* rec);

 private:
  static constexpr std::uint32_t kNil = 0xffffffffu;
  // Where a disk's time is: a bucket index < nb, or one of these.
  static constexpr std::uint32_t kTree = 0xfffffffeu, kOverflow = 0xfffffffdu, kIdle = 0xfffffffcu;
  CalendarNode& node(std::uint32_t disk) { return rec_[disk].calendar; }
  double time(std::uint32_t disk) const { return rec_[disk].event.time; }
  bool before(std::uint32_t a, std::uint32_t b) const {
    return time(a) < time(b) || (time(a) == time(b) && a < b);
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
    node(disk).prev = at;  // (the tree position)
  }
  void start_year();  // overflow -> a new year from its earliest time
  void build();       // the first top() after reset()

  DiskRecord* rec_ = nullptr;        // the records of the current public call, set at its start
  std::uint32_t size_ = 0;           // disks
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
  void reset(DiskRecord*, std::size_t n) { time_.assign(n, kNever); }
  void update(DiskRecord*, std::uint32_t disk, double time) { time_[disk] = time; }
  std::uint32_t top(DiskRecord*) const;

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
/// Storage: each disk's event (EventSlot and kind) and event count are in its record
/// (disk_record.hpp: the count in the scan line, where a prediction reads it for a new best
/// partner, the event beside the calendar node); every call takes the records of disks
/// 0 .. n - 1. The list itself keeps only the sorter.
template <class Sorter>
class EventList {
 public:
  void reset(DiskRecord* rec, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      rec[i].event = EventSlot{};
      rec[i].event_kind = EventKind::kNone;
      rec[i].count = 0;
    }
    sorter_.reset(rec, n);
  }
  void schedule(DiskRecord* rec, std::uint32_t disk, const Event& e) {
    DiskRecord& r = rec[disk];
    r.event = {e.time, e.partner, e.partner_events};
    r.event_kind = e.kind;
    sorter_.update(rec, disk, e.time);
  }
  std::uint32_t next(DiskRecord* rec) { return sorter_.top(rec); }
  Event event(const DiskRecord* rec, std::uint32_t disk) const {
    const DiskRecord& r = rec[disk];
    return {r.event.time, r.event.partner, r.event.partner_events, r.event_kind};
  }
  void invalidate(DiskRecord* rec, std::uint32_t disk) { ++rec[disk].count; }
  std::uint32_t count(const DiskRecord* rec, std::uint32_t disk) const { return rec[disk].count; }
  bool stale(const DiskRecord* rec, const Event& e) const {
    return e.kind == EventKind::kCollision && rec[e.partner].count != e.partner_events;
  }

 private:
  Sorter sorter_;
};

}  // namespace granflow::eddm
