#pragma once
// The event calendar: one entry per particle, keyed by the time of that particle's
// earliest event, ordered by (time, particle) so that ties pop in a fixed order and the
// pop sequence depends only on the keys (a queue rebuilt from a checkpoint pops exactly as
// the original did).
//
// A calendar queue (after G. Paul, J. Comput. Phys. 221, 615 (2007)): time is cut into
// buckets of equal width, each an unordered linked list; only the current bucket is kept
// as a small binary heap. Updating a key is O(1) on average (unlink, relink) instead of a
// sift through a heap of N entries, which matters because in a dilute gas most events are
// cell crossings that each move one key. Keys beyond the calendar's horizon wait in an
// overflow list that is sorted into buckets once per turn of the calendar. The bucket
// width is set from the keys at each rebuild (about two keys per bucket).
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace zerog::particles {

class EventQueue {
 public:
  explicit EventQueue(std::int32_t n = 0) { reset(n); }

  /// n entries, all at time +infinity.
  void reset(std::int32_t n) {
    node_.assign(static_cast<std::size_t>(n), Node{});
    rebuild(0.0);
  }
  std::int32_t size() const { return static_cast<std::int32_t>(node_.size()); }
  std::size_t memory_bytes() const {
    return node_.capacity() * sizeof(Node) + (head_.capacity() + heap_.capacity()) * sizeof(std::int32_t);
  }

  std::int32_t top() {
    settle();
    return heap_.empty() ? 0 : heap_[0];
  }
  double top_time() {
    settle();
    return heap_.empty() ? std::numeric_limits<double>::infinity() : node_[heap_[0]].time;
  }

  /// Sets the key of `id`.
  void update(std::int32_t id, double t) {
    remove(id);
    node_[id].time = t;
    insert(id);
  }

  /// Subtracts `origin` from every key (the time-origin reset keeps long runs precise) and
  /// re-fits the calendar to the keys.
  void shift(double origin) {
    for (auto& node : node_) node.time -= origin;
    rebuild(0.0);
  }

  /// Re-fits the bucket width to the keys; `now` is a lower bound of every key.
  void rebuild(double now) {
    const auto n = static_cast<std::int32_t>(node_.size());
    double sum = 0;
    std::int64_t finite = 0;
    for (const auto& node : node_)
      if (std::isfinite(node.time)) sum += node.time - now, ++finite;
    buckets_ = 16;  // a power of two: bucket numbers map to lists by a mask
    while (buckets_ < n) buckets_ *= 2;
    const double mean = finite > 0 ? sum / static_cast<double>(finite) : 1.0;
    width_ = mean > 0 ? 2.0 * mean / std::max<std::int32_t>(n, 1) : 1.0;
    inverse_width_ = 1.0 / width_;
    current_ = bucket_of(now);
    head_.assign(static_cast<std::size_t>(buckets_) + 1, -1);
    for (auto& node : node_) node.next = node.previous = -1, node.slot = kNowhere;
    heap_.clear();
    in_buckets_ = in_overflow_ = 0;
    for (std::int32_t i = 0; i < n; ++i) insert(i);
  }

 private:
  static constexpr std::int32_t kNowhere = -1;
  // node_[id].slot: >= 0 a bucket list (buckets_ is the overflow list); < -1 the heap, at
  // position -(slot + 2).
  static std::int32_t heap_slot(std::int32_t position) { return -(position + 2); }

  // Keys are never below the time origin (0), so truncation is the floor, without the
  // library call std::floor is on the baseline instruction set.
  std::int64_t bucket_of(double t) const {
    const double b = t * inverse_width_;
    return b < 9e18 ? static_cast<std::int64_t>(b) : std::numeric_limits<std::int64_t>::max();
  }
  bool before(std::int32_t a, std::int32_t b) const {
    return node_[a].time < node_[b].time || (node_[a].time == node_[b].time && a < b);
  }

  void insert(std::int32_t id) {
    const std::int64_t b = bucket_of(node_[id].time);
    if (b <= current_) return heap_push(id);
    const auto list = b < current_ + buckets_ ? static_cast<std::int32_t>(b & (buckets_ - 1)) : buckets_;
    link(id, list);
  }
  void remove(std::int32_t id) {
    const std::int32_t s = node_[id].slot;
    if (s >= 0) unlink(id);
    else if (s < -1) heap_erase(-(s + 2));
  }
  void link(std::int32_t id, std::int32_t list) {
    node_[id].slot = list;
    node_[id].previous = -1;
    node_[id].next = head_[list];
    if (head_[list] >= 0) node_[head_[list]].previous = id;
    head_[list] = id;
    ++(list == buckets_ ? in_overflow_ : in_buckets_);
  }
  void unlink(std::int32_t id) {
    if (node_[id].previous >= 0) node_[node_[id].previous].next = node_[id].next;
    else head_[node_[id].slot] = node_[id].next;
    if (node_[id].next >= 0) node_[node_[id].next].previous = node_[id].previous;
    --(node_[id].slot == buckets_ ? in_overflow_ : in_buckets_);
    node_[id].slot = kNowhere;
  }

  /// Moves the calendar forward until the current bucket holds the minimum.
  void settle() {
    while (heap_.empty()) {
      if (in_buckets_ == 0) {
        if (in_overflow_ == 0) return;
        jump_to_overflow_minimum();
        continue;
      }
      ++current_;
      if ((current_ & (buckets_ - 1)) == 0) sort_overflow();
      const auto list = static_cast<std::int32_t>(current_ & (buckets_ - 1));
      for (std::int32_t id = head_[list]; id >= 0;) {
        const std::int32_t following = node_[id].next;
        if (bucket_of(node_[id].time) <= current_) unlink(id), heap_push(id);
        id = following;
      }
    }
  }
  /// At the start of a turn, overflow keys within the new horizon go to their buckets.
  void sort_overflow() {
    for (std::int32_t id = head_[buckets_]; id >= 0;) {
      const std::int32_t following = node_[id].next;
      if (bucket_of(node_[id].time) < current_ + buckets_) unlink(id), insert(id);
      id = following;
    }
  }
  /// Every remaining key is far ahead: restart the calendar at the earliest of them.
  void jump_to_overflow_minimum() {
    double earliest = std::numeric_limits<double>::infinity();
    for (std::int32_t id = head_[buckets_]; id >= 0; id = node_[id].next) earliest = std::min(earliest, node_[id].time);
    if (!std::isfinite(earliest)) {  // nothing will ever happen: all keys are infinite
      for (std::int32_t id = head_[buckets_]; id >= 0;) {
        const std::int32_t following = node_[id].next;
        unlink(id), heap_push(id);
        id = following;
      }
      return;
    }
    rebuild(earliest);
  }

  void heap_place(std::int32_t k, std::int32_t id) { heap_[k] = id, node_[id].slot = heap_slot(k); }
  void heap_push(std::int32_t id) {
    heap_.push_back(id);
    heap_up(static_cast<std::int32_t>(heap_.size()) - 1);
  }
  void heap_erase(std::int32_t k) {
    const std::int32_t id = heap_[k], last = heap_.back();
    heap_.pop_back();
    node_[id].slot = kNowhere;
    if (id == last) return;
    heap_place(k, last);
    heap_up(k);
    heap_down(node_[last].slot < -1 ? -(node_[last].slot + 2) : k);
  }
  void heap_up(std::int32_t k) {
    const std::int32_t id = heap_[k];
    while (k > 0) {
      const std::int32_t parent = (k - 1) / 2;
      if (!before(id, heap_[parent])) break;
      heap_place(k, heap_[parent]);
      k = parent;
    }
    heap_place(k, id);
  }
  void heap_down(std::int32_t k) {
    const std::int32_t id = heap_[k], n = static_cast<std::int32_t>(heap_.size());
    while (true) {
      std::int32_t child = 2 * k + 1;
      if (child >= n) break;
      if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
      if (!before(heap_[child], id)) break;
      heap_place(k, heap_[child]);
      k = child;
    }
    heap_place(k, id);
  }

  struct Node {  // everything the calendar reads of one entry, together
    double time = std::numeric_limits<double>::infinity();
    std::int32_t next = -1, previous = -1, slot = kNowhere;
  };
  std::vector<Node> node_;
  std::vector<std::int32_t> head_, heap_;
  std::int32_t buckets_ = 16, in_buckets_ = 0, in_overflow_ = 0;
  std::int64_t current_ = 0;
  double width_ = 1.0, inverse_width_ = 1.0;
};

}  // namespace zerog::particles
