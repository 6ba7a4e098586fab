// Streaming KML writer: the trajectory as a track with timestamps, coloured by solution status, one
// epoch at a time in fixed memory. The track is a series of Placemarks, each a gx:Track (KML 2.2 with
// Google's extension, read by Google Earth and gpsbabel) of consecutive epochs of one status, of at most
// kSegmentPoints epochs (held until the segment is written), styled by that status ("#q<Q>", colours
// below). A segment after the first starts with the last epoch of the one before, so that the line is
// continuous (a reader counts epochs() + segments() - 1 track points). close() writes the last
// segment and the closing tags: a file that was closed is complete and well formed.
// Times: UTC ("2020-05-18T03:00:00.000Z"; inside a leap second 23:59:59.999). Coordinates: longitude,
// latitude (deg, 1e-9) and the ellipsoidal height (m); the track is drawn clamped to the ground (KML's
// "absolute" altitudes would be above the geoid).
// Colours (aabbggrr): fix green, float yellow, sbas magenta, dgps blue, single red, ppp cyan, dead
// reckoning grey, none black, unknown white.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "gilnav/io/trajectory.hpp"

namespace gilnav {

class OutputFile;

class KmlTrackWriter {
 public:
  static constexpr int kSegmentPoints = 256;
  // Throws Error when the file cannot be opened.
  KmlTrackWriter(const std::string& path, const std::string& name);
  ~KmlTrackWriter();
  KmlTrackWriter(const KmlTrackWriter&) = delete;
  KmlTrackWriter& operator=(const KmlTrackWriter&) = delete;

  // Throws Error on a write failure.
  void write(const TrajectoryEpoch& e);
  // Writes what is held and the closing tags, flushes and closes; throws Error on a write failure.
  void close();
  int epochs() const { return epochs_; }
  int segments() const { return segments_; }

 private:
  struct Point {
    GpsTime t;
    double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;
  };
  void flush_segment();
  std::unique_ptr<OutputFile> f_;
  std::string path_;
  std::array<Point, kSegmentPoints + 1> seg_;  // + the point carried over from the segment before
  int n_ = 0;                                  // points held
  bool carried_ = false;                       // seg_[0] is the previous segment's last point
  SolutionStatus status_ = SolutionStatus::Unknown;
  int epochs_ = 0, segments_ = 0;
};

}  // namespace gilnav
