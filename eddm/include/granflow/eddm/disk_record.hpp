#pragma once
/// \file disk_record.hpp
/// The per-disk state of the event loop, laid out by what one event touches together rather
/// than by the component that owns it. Every event reads and writes its disk(s) in most of
/// the components (the flight, the event list's event and count, the calendar's node, the
/// cell scheduler's link, the collision response, the best collision found), and every
/// prediction reads the flight and the cell link of some six neighbours; as one array per
/// component that was eight cache lines per disk at random places (~200 bytes), and at
/// N = 65536 38 misses per collision of a 1 MB cache (bench/README.md). So the components
/// keep their per-disk fields here instead, in one 128-byte record per disk (two aligned cache
/// lines) plus a 32-byte tail, and index them by disk:
///   - line 1, the scan line: what a neighbour scan reads of every disk it visits (the free
///     flight, the next disk in the cell's list and the unwrapped cell, the event count of a
///     new best partner);
///   - line 2: what an event of the disk itself reads and writes besides (the spin, the
///     inverse mass, the best collision, the scheduled event, the calendar node);
///   - the tail, a separate array: what only a collision (or a periodic wrap) touches.
/// DiskStreams (streaming.hpp) owns the storage, because it is reset and extracted with the
/// disks; each field is written only by the component named beside it, which (re)initializes
/// it in its own reset/build. Which fields share a line is a matter of speed only: nothing
/// here changes the arithmetic or the order of any event.
#include <cstddef>
#include <cstdint>

#include "granflow/eddm/kinematics.hpp"

namespace granflow::eddm {

enum class EventKind : std::uint8_t;  // event_queue.hpp

/// The free flight of a disk (DiskStreams): its centre is (x + vx (t - stamp), y + vy (t -
/// stamp)) at local time t; the orientation is in the line's omega and the tail's angle.
struct Flight {
  double x = 0.0, y = 0.0;    ///< centre at the stamp, in d
  double vx = 0.0, vy = 0.0;  ///< in d gamma_w
  double stamp = 0.0;         ///< local time of the stored centre and angle, in 1/gamma_w
  double radius = 0.0;        ///< at local time 0, in d
};

/// A disk's place in the cell grid (CellScheduler): the next disk of its cell's list (singly
/// linked) and its unwrapped cell coordinates.
struct CellLink {
  std::uint32_t next = 0xffffffffu;
  std::int32_t ux = 0, uy = 0;
};

/// An event without its kind (the kinds sit together at the end of line 2, to keep the record
/// at two lines): the time, and the partner disk (or Direction) and its event count.
struct EventSlot {
  double time = kNever;              ///< local, in 1/gamma_w
  std::uint32_t partner = 0;         ///< collision: the other disk; crossing, wrap: a Direction
  std::uint32_t partner_events = 0;  ///< collision: the partner's event count at prediction
};

/// A disk's node in the event calendar (CalendarSorter): where its time is (a bucket, the
/// tree, the overflow list or nowhere), the next disk of its bucket or overflow list, and
/// the previous one in the overflow list (bucket lists are singly linked); in the tree
/// (a tree node is in no list), prev holds its position there. The time it is sorted by is
/// the record's event.time.
struct CalendarNode {
  std::uint32_t where = 0;
  std::uint32_t next = 0;
  std::uint32_t prev = 0;  ///< overflow list: the previous disk; tree: the position
};

struct alignas(64) DiskRecord {
  // Line 1: the scan line.
  Flight flight;            ///< DiskStreams
  CellLink cell;            ///< CellScheduler
  std::uint32_t count = 0;  ///< EventList: the disk's event count (invalidations)
  // Line 2: the disk's own events.
  double omega = 0.0;     ///< DiskStreams: spin, in gamma_w
  double inv_mass = 0.0;  ///< Simulation: 1 / m, 0 for walls, in 1/m_p
  EventSlot best;         ///< Simulation: the earliest collision found at the last prediction
  EventSlot event;        ///< EventList: the scheduled event (CalendarSorter sorts its time)
  CalendarNode calendar;  ///< CalendarSorter
  EventKind best_kind;    ///< Simulation: kind of best (kCollision or kNone)
  EventKind event_kind;   ///< EventList: kind of event
};
static_assert(sizeof(DiskRecord) == 128, "two cache lines per disk");
static_assert(offsetof(DiskRecord, omega) == 64, "the scan line is the first cache line");

/// What only a collision (or a wrap, for the angle) reads and writes of a disk, apart from its
/// record: 32 bytes, two per cache line.
struct alignas(32) DiskTail {
  double angle = 0.0;           ///< DiskStreams: orientation at the stamp, in rad
  double inv_inertia = 0.0;     ///< Simulation: 1 / I, 0 for walls, in 1/(m_p d^2)
  double mass = 0.0;            ///< Simulation: m, 0 for walls (no kinetic stress), in m_p
  double last_collision = 0.0;  ///< Simulation: local time of the last collision (TC model)
};
static_assert(sizeof(DiskTail) == 32);

}  // namespace granflow::eddm
