#include "gilnav/pipeline/measurement_sources.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/filter/estimator.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav {

bool OutageWindows::contains(const GpsTime& t) const {
  const double s = t.tow();
  for (const auto& w : tow)
    if (s >= w.first && s <= w.second) return true;
  return false;
}

GnssObsSource::GnssObsSource(RinexObsReader& reader, const RunOptions& run, const OutageWindows& outages)
    : reader_(reader), run_(run), outages_(outages) {}

std::optional<GpsTime> GnssObsSource::peek() {
  while (!have_ && !done_) {
    if (!reader_.next(ep_)) {
      done_ = true;
      break;
    }
    if (ep_.flag >= 2 && ep_.flag <= 5) {
      ++epochs_skipped_;
      continue;
    }
    if (run_.start && ep_.time < *run_.start) continue;
    if (run_.end && ep_.time > *run_.end) {
      done_ = true;
      break;
    }
    if (run_.interval_s > 0.0) {
      const double r = std::fmod(ep_.time.tow(), run_.interval_s);
      if (r > 1e-3 && run_.interval_s - r > 1e-3) continue;
    }
    if (have_last_ && !(ep_.time > last_)) {
      ++epochs_skipped_;
      warnings_.push_back(reader_.path() + ":" + std::to_string(ep_.line) + ": epoch " + to_string(ep_.time) +
                          (ep_.time == last_ ? " repeats the previous one" : " goes back in time") + "; skipped");
      continue;
    }
    last_ = ep_.time;
    have_last_ = true;
    ++epochs_read_;
    if (outages_.contains(ep_.time)) {
      ++counts_["GNSS epochs cut by an outage window"];
      continue;
    }
    have_ = true;
  }
  if (!have_) return std::nullopt;
  return ep_.time;
}

void GnssObsSource::feed_next(Estimator& est) {
  if (!peek()) return;
  have_ = false;
  est.feed(ep_);
}

ImuSource::ImuSource(const ImuInputOptions& opt) : reader_(std::make_unique<ImuReader>(opt)) {}
ImuSource::~ImuSource() = default;

std::optional<GpsTime> ImuSource::peek() {
  if (!have_ && !done_) {
    have_ = reader_->next(rec_);
    done_ = !have_;
  }
  if (!have_) return std::nullopt;
  return rec_.t;
}

void ImuSource::feed_next(Estimator& est) {
  if (!peek()) return;
  have_ = false;
  est.feed(rec_);
}

void ImuSource::collect() {
  warnings_ = reader_->warnings();
  const ImuReadStats& s = reader_->stats();
  counts_.clear();
  auto put = [&](const char* k, int64_t v) {
    if (v > 0) counts_[k] = static_cast<int>(v);
  };
  put("imu rows malformed (skipped)", s.malformed_rows);
  put("imu rows with NaN or infinite values (skipped)", s.nan_rows);
  put("imu rows with a duplicate stamp (skipped)", s.duplicate_stamps);
  put("imu rows going back in time (skipped)", s.backward_stamps);
  put("imu rows repeating the previous values (logger duplicates, dropped)", s.duplicates_dropped);
  put("imu gaps (intervals beyond imu.max_gap_s)", s.gaps);
}

PositionFixSource::PositionFixSource(const std::string& path, const OutageWindows& outages, double default_sigma_m,
                                     double default_velocity_sigma_m_s)
    : outages_(outages), traj_(read_trajectory(path)), sigma_(default_sigma_m), vsigma_(default_velocity_sigma_m_s) {}

std::optional<GpsTime> PositionFixSource::peek() {
  while (next_ < traj_.epochs.size()) {
    const TrajectoryEpoch& e = traj_.epochs[next_];
    if (e.status == SolutionStatus::None) {
      ++counts_["position fixes without a solution"];
      ++next_;
      continue;
    }
    if (outages_.contains(e.t)) {
      ++counts_["position fixes cut by an outage window"];
      ++next_;
      continue;
    }
    return e.t;
  }
  return std::nullopt;
}

void PositionFixSource::feed_next(Estimator& est) {
  if (!peek()) return;
  const PositionFix f = position_fix_from_epoch(traj_.epochs[next_++], sigma_, vsigma_);
  ++counts_["position fixes fed"];
  est.feed(f);
}

LidarSweepSource::LidarSweepSource(const std::string& index_path, const RunOptions& run, double rotation_hz)
    : index_path_(index_path), run_(run), period_s_(1.0 / rotation_hz) {
  const size_t slash = index_path.find_last_of('/');
  dir_ = slash == std::string::npos ? std::string(".") : index_path.substr(0, slash);
  entries_ = read_scan_index_csv(index_path);
}

std::optional<GpsTime> LidarSweepSource::peek() {
  while (!have_ && next_ < entries_.size()) {
    const ScanIndexEntry& e = entries_[next_++];
    const auto t0 = GpsTime::checked_from_week_tow(e.gps_week, e.tow_s);
    const std::string path = e.file.empty() || e.file[0] == '/' ? e.file : dir_ + "/" + e.file;
    if (!t0) {
      ++counts_["lidar sweeps with a bad time (skipped)"];
      warnings_.push_back(index_path_ + ": scan " + std::to_string(e.index) + ": bad GPS week / time of week; skipped");
      continue;
    }
    if (run_.start && *t0 < *run_.start) continue;
    if (run_.end && *t0 > *run_.end) {
      next_ = entries_.size();
      break;
    }
    if (have_last_ && !(*t0 > last_)) {
      ++counts_["lidar sweeps not after the previous one (skipped)"];
      warnings_.push_back(index_path_ + ": scan " + std::to_string(e.index) + " at " + to_string(*t0) +
                          (*t0 == last_ ? " repeats the previous time" : " goes back in time") + "; skipped");
      continue;
    }
    try {
      int dropped = 0;
      sweep_ = read_point_cloud(path, &dropped);
      if (dropped > 0) counts_["lidar points non-finite (dropped)"] += dropped;
    } catch (const Error& ex) {
      ++counts_["lidar sweeps unreadable (skipped)"];
      warnings_.push_back(std::string(ex.what()) + "; sweep skipped");
      continue;
    }
    sweep_.t_start = *t0;
    sweep_.duration_s = period_s_;
    sweep_.source = path;
    last_ = *t0;
    have_last_ = true;
    ++counts_["lidar sweeps read"];
    have_ = true;
  }
  if (!have_) return std::nullopt;
  return sweep_.t_end();
}

void LidarSweepSource::feed_next(Estimator& est) {
  if (!peek()) return;
  have_ = false;
  est.feed(sweep_);
}

}  // namespace gilnav
