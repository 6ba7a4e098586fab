// Every output of a run, as one SolutionSink the estimator publishes to (replay and the real-time loop):
//   DIR/trajectory.csv                     always
//   DIR/trajectory.tum, .kitti (+ _times), .pos (RTKLIB), .kml   per output.trajectory_formats
//   NMEA 0183 streams                      output.nmea (file:, tcp:, udp:, -), output.nmea_rate_hz,
//                                          output.nmea_sentences, output.nmea_talker, output.nmea_tcp_*
// The .kml track is decimated to output.kml_interval_s and the NMEA streams to output.nmea_rate_hz (on
// the grid of the data time: one per interval, the first solution in it); the other files get every
// solution. publish() allocates nothing once every output has had its first epoch (the estimator
// thread of `gilnav rt` calls it): sentences are formatted into a buffer of this object and sent from
// it. A write failure of a file (trajectory files, file: and - NMEA outputs) is an Error thrown by
// publish(); network outputs never throw and never block (they drop and count instead).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/filter/estimator.hpp"
#include "gilnav/io/byte_output.hpp"
#include "gilnav/io/nmea.hpp"
#include "gilnav/io/trajectory_writer.hpp"
#include "gilnav/pipeline/run_summary.hpp"

namespace gilnav {

struct RunConfig;
class RtklibPosWriter;
class KmlTrackWriter;

class SolutionOutputs final : public SolutionSink {
 public:
  // Opens every output (a tcp: output listens from here on). Throws Error naming the file, or the key
  // output.nmea and the URI, for one that cannot be opened.
  SolutionOutputs(const RunConfig& cfg, const std::string& out_dir, const TrajectoryColumns& cols);
  // Closes what close() did not, without reporting (the files are complete as far as they could be written).
  ~SolutionOutputs() override;
  SolutionOutputs(const SolutionOutputs&) = delete;
  SolutionOutputs& operator=(const SolutionOutputs&) = delete;

  void publish(const TrajectoryEpoch& e) override;
  // Completes every file (the KML's closing tags included) and closes the streams; throws the first
  // Error of a file that could not be written, after closing all of them. Calling it again does nothing.
  void close();

  int rows() const { return rows_; }
  const std::optional<GpsTime>& first() const { return first_; }
  const std::optional<GpsTime>& last() const { return last_; }
  // Every output with its counters (for RunSummary::outputs; allocates: call it at the end or rarely).
  std::vector<OutputReport> report() const;
  // The NMEA streams, in the order of output.nmea (their counters; port() of a tcp: output).
  const std::vector<std::unique_ptr<ByteOutput>>& nmea_outputs() const { return nmea_; }

 private:
  // One output per interval of data time, on the grid of the GPS week (interval 0: every epoch).
  struct Decimator {
    double rate_hz = 0.0;  // 0: every epoch
    int week = -1;
    long long slot = -1;
    bool take(const GpsTime& t);
  };
  void write_nmea(const TrajectoryEpoch& e);

  std::vector<std::unique_ptr<TrajectoryStreamWriter>> writers_;
  std::unique_ptr<RtklibPosWriter> pos_;
  std::unique_ptr<KmlTrackWriter> kml_;
  std::string pos_path_, kml_path_;
  Decimator kml_rate_, nmea_rate_;
  std::vector<std::unique_ptr<ByteOutput>> nmea_;
  std::vector<NmeaSentence> sentences_;
  char talker_[3] = "GN";
  char msg_[ByteOutput::kMaxMessage];
  int rows_ = 0;
  std::optional<GpsTime> first_, last_;
  bool closed_ = false;
};

}  // namespace gilnav
