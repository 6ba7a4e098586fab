// One sensor's fixed-capacity buffer in the real-time loop: a ring of measurements preallocated when the
// loop starts, filled by the sensor's producer thread and emptied by the estimator thread. Entries move
// by swap, so that once every slot has held a measurement of the run's largest size nothing is
// allocated. All members are guarded by the loop's one mutex (RtShared::m).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gilnav/core/time.hpp"
#include "gilnav/filter/estimator.hpp"
#include "gilnav/pipeline/rt_options.hpp"
#include "gilnav/pipeline/run_summary.hpp"
#include "latency_histogram.hpp"

namespace gilnav {

using RtClock = std::chrono::steady_clock;

class RtChannel {
 public:
  RtChannel(RtSensor sensor, const RtSensorOptions& opt)
      : sensor_(sensor), meta_(static_cast<size_t>(opt.buffer)), deadline_ms_(opt.deadline_ms) {
    report.buffer_capacity = opt.buffer;
    report.deadline_ms = opt.deadline_ms;
  }
  virtual ~RtChannel() = default;
  RtSensor sensor() const { return sensor_; }
  int priority() const { return static_cast<int>(sensor_); }
  const char* name() const { return rt_sensor_name(sensor_); }

  bool empty() const { return count_ == 0; }
  bool full() const { return count_ == meta_.size(); }
  size_t size() const { return count_; }
  size_t capacity() const { return meta_.size(); }
  const GpsTime& front_stamp() const { return meta_[head_].stamp; }
  RtClock::time_point front_arrival() const { return meta_[head_].arrival; }
  // Consumer: moves the front into the consumer's slot (then feed_taken outside the lock).
  void take(GpsTime& stamp, RtClock::time_point& arrival) {
    stamp = meta_[head_].stamp;
    arrival = meta_[head_].arrival;
    take_slot(head_);
    head_ = (head_ + 1) % meta_.size();
    --count_;
  }
  virtual void feed_taken(Estimator& est) = 0;

  // A lower bound of the stamps still to come when the producer knows it (its file is read ahead): used
  // only by the unpaced run, whose merge then equals the replay's exactly.
  std::optional<GpsTime> watermark;
  bool done = false;         // the producer has ended
  bool stopped = false;      // ended by an injected fault (the sensor went quiet)
  std::optional<GpsTime> last_arrived;  // stamp of the newest arrival
  double min_spacing_s = 0.0;           // smallest step between arrivals seen (0: unknown)
  std::optional<GpsTime> last_taken;
  bool silent = false;
  RtSensorReport report;
  LatencyHistogram total, window;
  double deadline_ms() const { return deadline_ms_; }

  // Producer side: bookkeeping of an arrival (the typed push moves the payload).
  void note_arrival(const GpsTime& stamp) {
    if (last_arrived) {
      const double d = stamp - *last_arrived;
      if (d > 0.0 && (min_spacing_s == 0.0 || d < min_spacing_s)) min_spacing_s = d;
    }
    last_arrived = stamp;
    ++report.received;
  }
  // The earliest stamp this sensor is expected to deliver next by what it has shown: its last stamp plus
  // 90 % of its smallest step (a sensor that comes sooner than that is taken as late); nullopt when
  // unknown (fewer than two arrivals).
  std::optional<GpsTime> expected_next() const {
    if (!last_arrived || min_spacing_s <= 0.0) return std::nullopt;
    return *last_arrived + 0.9 * min_spacing_s;
  }

 protected:
  struct Meta {
    GpsTime stamp;
    RtClock::time_point arrival;
  };
  virtual void take_slot(size_t i) = 0;
  // Index of the slot for a new entry; when full, the oldest entry is dropped (the caller decided).
  size_t push_index(const GpsTime& stamp, RtClock::time_point arrival) {
    if (full()) {
      head_ = (head_ + 1) % meta_.size();
      --count_;
      ++report.dropped;
    }
    const size_t i = (head_ + count_) % meta_.size();
    meta_[i] = {stamp, arrival};
    ++count_;
    if (static_cast<int>(count_) > report.buffer_max_fill) report.buffer_max_fill = static_cast<int>(count_);
    return i;
  }

 private:
  RtSensor sensor_;
  std::vector<Meta> meta_;
  size_t head_ = 0, count_ = 0;
  double deadline_ms_;
};

template <class T>
class RtTypedChannel final : public RtChannel {
 public:
  RtTypedChannel(RtSensor sensor, const RtSensorOptions& opt) : RtChannel(sensor, opt), slots_(static_cast<size_t>(opt.buffer)) {}
  // Swaps `value` into the ring (the caller's buffer gets a slot's old contents back, keeping capacity).
  void push(T& value, const GpsTime& stamp, RtClock::time_point arrival) {
    using std::swap;
    swap(slots_[push_index(stamp, arrival)], value);
  }
  void feed_taken(Estimator& est) override { est.feed(taken_); }

 private:
  void take_slot(size_t i) override {
    using std::swap;
    swap(slots_[i], taken_);
  }
  std::vector<T> slots_;
  T taken_;
};

}  // namespace gilnav
