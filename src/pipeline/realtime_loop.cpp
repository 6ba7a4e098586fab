#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "gilnav/core/error.hpp"
#include "gilnav/io/lidar_sweep.hpp"
#include "gilnav/pipeline/realtime.hpp"
#include "gilnav/pipeline/run_config.hpp"
#include "rt_channel.hpp"
#include "rt_health.hpp"
#include "run_session.hpp"

namespace gilnav {
namespace {

// What every thread of the loop shares. Channels are guarded by m.
struct RtShared {
  explicit RtShared(const RtOptions& o, const std::atomic<bool>* ext) : opt(o), external_stop(ext) {}
  const RtOptions& opt;
  const std::atomic<bool>* external_stop;
  std::mutex m;
  std::condition_variable data_cv;   // a producer pushed or ended
  std::condition_variable space_cv;  // the estimator took an entry
  std::mutex sleep_m;
  std::condition_variable sleep_cv;  // producers pacing; woken at stop
  std::atomic<bool> quit{false};
  bool paced = true;
  double speed = 1.0;
  RtClock::time_point wall0;
  GpsTime data0;

  bool stopping() const { return quit.load(std::memory_order_relaxed) || (external_stop && external_stop->load(std::memory_order_relaxed)); }
  RtClock::time_point wall_of(const GpsTime& t) const {
    return wall0 + std::chrono::duration_cast<RtClock::duration>(std::chrono::duration<double>((t - data0) / speed));
  }
  void stop_all() {
    quit = true;
    data_cv.notify_all();
    space_cv.notify_all();
    sleep_cv.notify_all();
  }
};

// Takes what a measurement source feeds (the sources stay as the replay has them: skips, outages,
// warnings), for the producer to move into its ring.
template <class T>
class Capture final : public Estimator {
 public:
  using Estimator::feed;
  explicit Capture(T& dst) : dst_(dst) {}
  void feed(const T& x) override { dst_ = x; }
  EstimatorStats stats() const override { return {}; }

 private:
  T& dst_;
};

// A clock jump injected into a sensor's stamps (the payload carries the time the estimator reads).
void shift_time(ImuRecord& m, double dt) { m.t += dt; }
void shift_time(ObsEpoch& m, double dt) { m.time += dt; }
void shift_time(PositionFix& m, double dt) { m.t += dt; }
void shift_time(LidarSweep& m, double dt) { m.t_start += dt; }

template <class T>
void produce(MeasurementSource& src, RtTypedChannel<T>& ch, RtShared& sh, std::string& error) noexcept {
  try {
    T scratch;
    Capture<T> cap(scratch);
    const RtFaults& f = sh.opt.faults;
    const std::string name = ch.name();
    const bool faults = sh.paced;  // faults model arrival timing: paced runs only
    const bool stop_me = faults && f.stop_sensor == name, late_me = faults && f.late_sensor == name;
    const bool jump_me = faults && f.jump_sensor == name;
    const bool drop_oldest = ch.sensor() == RtSensor::Lidar && sh.paced;
    const double delay_s = sh.opt.of(ch.sensor()).delay_s;
    for (;;) {
      if (sh.stopping()) break;
      const auto t = src.peek();
      if (!t) break;
      const double since = *t - sh.data0;
      if (stop_me && since >= f.stop_after_s) {
        std::lock_guard<std::mutex> lk(sh.m);
        ch.stopped = true;
        break;
      }
      src.feed_next(cap);
      GpsTime stamp = *t;
      if (jump_me && since >= f.jump_at_s) {
        stamp += f.jump_s;
        shift_time(scratch, f.jump_s);
      }
      if (sh.paced) {
        double d = delay_s;
        if (late_me && since >= f.late_from_s && since <= f.late_to_s) d += f.late_delay_s;
        const auto due = sh.wall_of(*t + d);
        std::unique_lock<std::mutex> lk(sh.sleep_m);
        sh.sleep_cv.wait_until(lk, due, [&] { return sh.stopping(); });
        if (sh.stopping()) break;
      }
      {
        std::unique_lock<std::mutex> lk(sh.m);
        if (ch.full() && !drop_oldest) {
          ++ch.report.producer_waits;
          sh.space_cv.wait(lk, [&] { return !ch.full() || sh.stopping(); });
          if (sh.stopping()) break;
        }
        ch.note_arrival(stamp);
        ch.push(scratch, stamp, RtClock::now());
        ch.watermark = stamp;  // until the next one is read
      }
      sh.data_cv.notify_one();
      if (!sh.paced) {  // read ahead: the next stamp lets the unpaced merge go on without waiting
        const auto nx = src.peek();
        std::lock_guard<std::mutex> lk(sh.m);
        if (nx) ch.watermark = jump_me && (*nx - sh.data0) >= f.jump_at_s ? *nx + f.jump_s : *nx;
        else ch.done = true;
      }
      sh.data_cv.notify_one();
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lk(sh.m);
    error = std::string(ch.name()) + " input stopped: " + e.what();
  } catch (...) {
    std::lock_guard<std::mutex> lk(sh.m);
    error = std::string(ch.name()) + " input stopped by an unknown error";
  }
  {
    std::lock_guard<std::mutex> lk(sh.m);
    ch.done = true;
  }
  sh.data_cv.notify_all();
}

// The channel whose front may be processed now, or nullptr (then *wait_until says until when to wait
// at most). Called with sh.m held.
RtChannel* next_due(const std::vector<RtChannel*>& chans, const RtShared& sh, RtClock::time_point now, RtClock::time_point* wait_until) {
  RtChannel* cand = nullptr;
  for (auto* c : chans)
    if (!c->empty() && (!cand || c->front_stamp() < cand->front_stamp() ||
                        (c->front_stamp() == cand->front_stamp() && c->priority() < cand->priority())))
      cand = c;
  if (!cand) return nullptr;
  const GpsTime& t = cand->front_stamp();
  bool ok = true;
  for (auto* c : chans) {
    if (c == cand || !c->empty() || c->done) continue;
    if (!sh.paced) {
      ok = c->watermark && (t < *c->watermark || (t == *c->watermark && cand->priority() < c->priority()));
    } else {
      const auto en = c->expected_next();
      ok = en && t < *en;
    }
    if (!ok) break;
  }
  if (ok) return cand;
  if (sh.paced) {
    const auto hold = cand->front_arrival() + std::chrono::duration_cast<RtClock::duration>(std::chrono::duration<double>(sh.opt.reorder_window_s));
    if (now >= hold) return cand;
    *wait_until = std::min(*wait_until, hold);
  }
  return nullptr;
}

struct RtLoop {
  RunSession& r;
  RtShared& sh;
  std::vector<RtChannel*> chans;
  RtHealthLog& health;
  const RtHooks* hooks;
  RtReport rep;
  std::optional<GpsTime> filter_time;
  RtClock::time_point next_health;

  void health_tick(RtClock::time_point now) {  // sh.m held
    if (now < next_health) return;
    for (auto* c : chans) {
      const bool quiet = (!c->done || c->stopped) && filter_time &&
                         (!c->last_arrived || *filter_time - *c->last_arrived > sh.opt.silent_after_s);
      if (quiet != c->silent) {
        c->silent = quiet;
        if (quiet)
          r.loop_warnings.push_back(std::string("rt: ") + c->name() + " silent: no data for more than " + std::to_string(sh.opt.silent_after_s) +
                                    " s before GPST " + to_string(*filter_time) + " (the filter goes on without it)");
        else
          r.loop_warnings.push_back(std::string("rt: ") + c->name() + " back at GPST " + to_string(*filter_time));
      }
    }
    const double wall_s = std::chrono::duration<double>(now - sh.wall0).count();
    health.write(wall_s, filter_time ? &*filter_time : nullptr, chans);
    const auto period = std::chrono::duration_cast<RtClock::duration>(std::chrono::duration<double>(sh.opt.health_period_s));
    while (next_health <= now) next_health += period;
  }

  void run() {
    next_health = sh.wall0 + std::chrono::duration_cast<RtClock::duration>(std::chrono::duration<double>(sh.opt.health_period_s));
    for (;;) {
      RtChannel* c = nullptr;
      GpsTime stamp;
      RtClock::time_point arrival;
      {
        std::unique_lock<std::mutex> lk(sh.m);
        for (;;) {
          if (sh.stopping()) break;
          const auto now = RtClock::now();
          health_tick(now);
          RtClock::time_point until = next_health;
          c = next_due(chans, sh, now, &until);
          if (c) {
            c->take(stamp, arrival);
            break;
          }
          bool all_done = true;
          for (auto* ch : chans) all_done = all_done && ch->done && ch->empty();
          if (all_done) break;
          sh.data_cv.wait_until(lk, until);
        }
      }
      if (!c) break;
      sh.space_cv.notify_all();
      // Unpaced, a measurement waits in its buffer by design (the producers read ahead): its latency is
      // counted from when the loop took it, i.e. the processing time.
      if (!sh.paced) arrival = RtClock::now();
      step(*c, stamp, arrival);
    }
  }

  void step(RtChannel& c, const GpsTime& stamp, RtClock::time_point arrival) {
    RtSensorReport& q = c.report;
    const bool back = c.last_taken && stamp < *c.last_taken;
    if (back) ++q.time_back;
    else if (c.last_taken && stamp - *c.last_taken > std::max(sh.opt.gap_report_s, 10.0 * c.min_spacing_s)) ++q.gaps;
    c.last_taken = stamp;
    if (filter_time && stamp < *filter_time) {
      ++q.late;
      if (hooks && hooks->after_step) hooks->after_step(stamp, c.sensor());
      return;
    }
    try {
      c.feed_taken(*r.est);
    } catch (const std::exception& e) {
      if (rep.estimator_errors++ < 20) r.loop_warnings.push_back(std::string("rt: ") + c.name() + " at GPST " + to_string(stamp) + ": " + e.what());
    } catch (...) {
      ++rep.estimator_errors;
    }
    filter_time = stamp;
    ++q.fed;
    const double ms = std::chrono::duration<double, std::milli>(RtClock::now() - arrival).count();
    c.total.add(ms);
    c.window.add(ms);
    if (c.deadline_ms() > 0.0 && ms > c.deadline_ms()) ++q.deadline_misses;
    if (hooks && hooks->after_step) hooks->after_step(stamp, c.sensor());
  }
};

template <class T>
struct Tag {
  using type = T;
};

template <class T>
std::thread start_producer(MeasurementSource& src, RtTypedChannel<T>& ch, RtShared& sh, std::string& err) {
  return std::thread([&src, &ch, &sh, &err] { produce(src, ch, sh, err); });
}

void run_loop(RunSession& r, const std::atomic<bool>* stop, const RtHooks* hooks) {
  const RtOptions& opt = r.cfg.rt;
  RtShared sh(opt, stop);
  sh.paced = opt.speed > 0.0;
  sh.speed = sh.paced ? opt.speed : 1.0;
  // The run's first stamp: pacing starts there.
  std::optional<GpsTime> first;
  for (auto& s : r.sources) {
    const auto t = s->peek();
    if (t && (!first || *t < *first)) first = t;
  }
  if (!first) {
    r.est->finish();
    return;
  }
  sh.data0 = *first;
  RtHealthLog health(opt.health_log.empty() ? std::string()
                     : opt.health_log == "-" ? std::string("-")
                                             : r.out_dir + "/" + opt.health_log);

  std::vector<std::unique_ptr<RtChannel>> owned;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(r.sources.size());
  RtLoop loop{r, sh, {}, health, hooks, {}, std::nullopt, {}};
  // Threads are joined on every path (an exception below stops the producers first).
  struct Joiner {
    RtShared& sh;
    std::vector<std::thread>& th;
    ~Joiner() {
      sh.stop_all();
      for (auto& t : th)
        if (t.joinable()) t.join();
    }
  } joiner{sh, threads};
  sh.wall0 = RtClock::now();
  for (size_t i = 0; i < r.sources.size(); ++i) {
    MeasurementSource& src = *r.sources[i];
    const auto sensor = static_cast<RtSensor>(src.priority());
    const RtSensorOptions& so = opt.of(sensor);
    auto add = [&](auto tag) {
      using T = typename decltype(tag)::type;
      auto ch = std::make_unique<RtTypedChannel<T>>(sensor, so);
      threads.push_back(start_producer(src, *ch, sh, errors[i]));
      owned.push_back(std::move(ch));
    };
    switch (sensor) {
      case RtSensor::Imu: add(Tag<ImuRecord>{}); break;
      case RtSensor::Fix: add(Tag<PositionFix>{}); break;
      case RtSensor::Gnss: add(Tag<ObsEpoch>{}); break;
      case RtSensor::Lidar: add(Tag<LidarSweep>{}); break;
    }
    loop.chans.push_back(owned.back().get());
  }
  // The estimator runs on its own thread, below the sensors' priority (as a unit's drivers preempt its
  // navigation task): a producer due while a LiDAR frame is computed gets the core at once, on one core too.
  std::exception_ptr loop_error;
  std::thread estimator([&] {
    if (opt.estimator_nice > 0) {
      errno = 0;
      const int now = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
      if (errno == 0) ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), std::min(19, now + opt.estimator_nice));
    }
    try {
      loop.run();
    } catch (...) {
      loop_error = std::current_exception();
    }
  });
  estimator.join();
  if (loop_error) std::rethrow_exception(loop_error);
  const bool by_signal = stop && stop->load();
  sh.stop_all();
  for (auto& t : threads) t.join();
  {
    std::lock_guard<std::mutex> lk(sh.m);
    loop.health_tick(loop.next_health);  // the last period
  }
  r.est->finish();

  RtReport& rep = loop.rep;
  rep.speed = opt.speed;
  rep.stopped_by_signal = by_signal;
  rep.health_lines = health.lines();
  rep.peak_rss_mb = peak_rss_mb();
  for (auto* c : loop.chans) {
    RtSensorReport q = c->report;
    q.latency_p50_ms = c->total.quantile_ms(0.5);
    q.latency_p99_ms = c->total.quantile_ms(0.99);
    q.latency_max_ms = c->total.max_ms();
    q.silent_at_end = c->silent;
    rep.sensors[c->name()] = q;
    if (c->sensor() == RtSensor::Imu) r.sum.imu_records = static_cast<int>(q.fed);
    if (q.dropped > 0)
      r.loop_warnings.push_back(std::string("rt: ") + std::to_string(q.dropped) + " " + c->name() + " measurements dropped (buffer of " +
                                std::to_string(q.buffer_capacity) + " full: the estimator fell behind)");
    if (q.late > 0)
      r.loop_warnings.push_back(std::string("rt: ") + std::to_string(q.late) + " " + c->name() +
                                " measurements rejected as late (older than the filter time when taken)");
    if (q.time_back > 0) r.loop_warnings.push_back(std::string("rt: ") + c->name() + " time went back " + std::to_string(q.time_back) + " times");
  }
  if (health.write_failures() > 0) r.loop_warnings.push_back("rt: " + std::to_string(health.write_failures()) + " health lines could not be written");
  for (const auto& e : errors)
    if (!e.empty()) r.loop_warnings.push_back("rt: " + e);
  r.sum.realtime = rep;
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);  // an input that broke off: the summary records it (run_session)
}

}  // namespace

RunSummary run_realtime(const RunConfig& cfg, const std::string& config_yaml, const std::string& out_dir,
                        const std::atomic<bool>* stop, const RtHooks* hooks) {
  return run_session(cfg, config_yaml, out_dir, [stop, hooks](RunSession& r) { run_loop(r, stop, hooks); });
}

}  // namespace gilnav
