#include "gilnav/pipeline/solution_outputs.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/io/kml_writer.hpp"
#include "gilnav/io/rtklib_pos_writer.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav {

bool SolutionOutputs::Decimator::take(const GpsTime& t) {
  if (rate_hz <= 0.0) return true;
  const long long s = static_cast<long long>(std::floor(t.tow() * rate_hz + 1e-6));
  if (t.week() == week && s == slot) return false;
  week = t.week();
  slot = s;
  return true;
}

SolutionOutputs::SolutionOutputs(const RunConfig& cfg, const std::string& out_dir, const TrajectoryColumns& cols) {
  using F = TrajectoryStreamWriter::Format;
  const OutputOptions& o = cfg.output;
  writers_.push_back(std::make_unique<TrajectoryStreamWriter>(out_dir + "/trajectory.csv", F::Csv, cols));
  for (const auto& f : o.trajectory_formats) {
    if (f == "tum") writers_.push_back(std::make_unique<TrajectoryStreamWriter>(out_dir + "/trajectory.tum", F::Tum, cols));
    if (f == "kitti")
      writers_.push_back(
          std::make_unique<TrajectoryStreamWriter>(out_dir + "/trajectory.kitti", F::Kitti, cols, out_dir + "/trajectory.kitti_times"));
    if (f == "pos" && !pos_) {
      pos_path_ = out_dir + "/trajectory.pos";
      pos_ = std::make_unique<RtklibPosWriter>(
          pos_path_, o.pos_time == "week_tow" ? RtklibPosWriter::TimeForm::WeekTow : RtklibPosWriter::TimeForm::Calendar, cols.velocity,
          "gilnav, mode " + cfg.run.mode);
    }
    if (f == "kml" && !kml_) {
      kml_path_ = out_dir + "/trajectory.kml";
      kml_ = std::make_unique<KmlTrackWriter>(kml_path_, "gilnav " + cfg.run.mode);
    }
  }
  kml_rate_.rate_hz = o.kml_interval_s > 0.0 ? 1.0 / o.kml_interval_s : 0.0;
  nmea_rate_.rate_hz = o.nmea_rate_hz;
  for (const auto& s : o.nmea_sentences)
    if (const auto n = parse_nmea_sentence(s)) sentences_.push_back(*n);
  talker_[0] = o.nmea_talker.size() > 0 ? o.nmea_talker[0] : 'G';
  talker_[1] = o.nmea_talker.size() > 1 ? o.nmea_talker[1] : 'N';
  ByteOutputOptions bo;
  bo.tcp_max_clients = o.nmea_tcp_max_clients;
  bo.tcp_stall_s = o.nmea_tcp_stall_s;
  bo.tcp_send_buffer_bytes = o.nmea_tcp_send_buffer_bytes;
  for (const auto& uri : o.nmea) nmea_.push_back(open_byte_output(uri, bo, "output.nmea"));
}

SolutionOutputs::~SolutionOutputs() {
  try {
    close();
  } catch (const std::exception&) {  // abandoned: an exception is on its way, or the caller did not close
  }
}

void SolutionOutputs::publish(const TrajectoryEpoch& e) {
  for (auto& w : writers_) w->write(e);
  if (pos_) pos_->write(e);
  if (kml_ && kml_rate_.take(e.t)) kml_->write(e);
  if (!nmea_.empty() && nmea_rate_.take(e.t)) write_nmea(e);
  if (!first_) first_ = e.t;
  last_ = e.t;
  ++rows_;
}

void SolutionOutputs::write_nmea(const TrajectoryEpoch& e) {
  size_t len = 0;
  int n = 0;
  for (NmeaSentence s : sentences_) {
    const size_t k = format_nmea(s, e, talker_, msg_ + len, sizeof msg_ - len);
    if (k == 0) break;
    len += k;
    ++n;
  }
  for (auto& out : nmea_) out->send(std::string_view(msg_, len), n);
}

void SolutionOutputs::close() {
  if (closed_) return;
  closed_ = true;
  std::optional<Error> first_error;
  auto guarded = [&](auto&& f) {
    try {
      f();
    } catch (const Error& err) {
      if (!first_error) first_error = err;
    }
  };
  for (auto& w : writers_) guarded([&] { w->close(); });
  if (pos_) guarded([&] { pos_->close(); });
  if (kml_) guarded([&] { kml_->close(); });
  for (auto& s : nmea_) guarded([&] { s->close(); });
  if (first_error) throw *first_error;
}

std::vector<OutputReport> SolutionOutputs::report() const {
  std::vector<OutputReport> r;
  for (const auto& w : writers_) {
    OutputReport x;
    x.output = w->path();
    const auto dot = x.output.rfind('.');
    x.format = dot == std::string::npos ? "" : x.output.substr(dot + 1);
    x.records = w->rows();
    r.push_back(x);
  }
  if (pos_) r.push_back(OutputReport{pos_path_, "pos", pos_->rows(), std::nullopt});
  if (kml_) r.push_back(OutputReport{kml_path_, "kml", kml_->epochs(), std::nullopt});
  for (const auto& s : nmea_) r.push_back(OutputReport{s->stats().uri, "nmea", s->stats().sentences_written, s->stats()});
  return r;
}

}  // namespace gilnav
