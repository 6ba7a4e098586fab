#include "gilnav/io/kml_writer.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/output_file.hpp"

namespace gilnav {
namespace {

struct StatusStyle {
  const char* id;
  const char* name;
  const char* colour;  // aabbggrr
};

constexpr StatusStyle kStyles[] = {
    {"q0", "no solution", "ff000000"}, {"q1", "fix", "ff00ff00"},    {"q2", "float", "ff00ffff"},
    {"q3", "sbas", "ffff00ff"},        {"q4", "dgps", "ffff0000"},   {"q5", "single", "ff0000ff"},
    {"q6", "ppp", "ffffff00"},         {"q7", "dead reckoning", "ff808080"}, {"qu", "unknown", "ffffffff"},
};

const StatusStyle& style_of(SolutionStatus s) {
  const int q = static_cast<int>(s);
  return q >= 0 && q <= 7 ? kStyles[q] : kStyles[8];
}

// Text for XML character data: &, < and > escaped.
std::string xml_text(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&') o += "&amp;";
    else if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else o += c;
  }
  return o;
}

}  // namespace

KmlTrackWriter::KmlTrackWriter(const std::string& path, const std::string& name) : f_(std::make_unique<OutputFile>(path)), path_(path) {
  f_->write("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
  f_->write("<kml xmlns=\"http://www.opengis.net/kml/2.2\" xmlns:gx=\"http://www.google.com/kml/ext/2.2\">\n<Document>\n");
  f_->printf("<name>%s</name>\n", xml_text(name).c_str());
  for (const StatusStyle& s : kStyles)
    f_->printf("<Style id=\"%s\"><LineStyle><color>%s</color><width>3</width></LineStyle>"
               "<IconStyle><color>%s</color><scale>0.5</scale></IconStyle></Style>\n",
               s.id, s.colour, s.colour);
  f_->write("<Folder>\n<name>track</name>\n");
}

KmlTrackWriter::~KmlTrackWriter() = default;

void KmlTrackWriter::write(const TrajectoryEpoch& e) {
  if (!f_) throw Error(path_ + ": write after close");
  if (n_ > (carried_ ? 1 : 0) && (e.status != status_ || n_ == static_cast<int>(seg_.size()))) {
    flush_segment();
    seg_[0] = seg_[static_cast<size_t>(n_ - 1)];
    n_ = 1;
    carried_ = true;
  }
  status_ = e.status;
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  seg_[static_cast<size_t>(n_++)] = Point{e.t, g.lat * kRadToDeg, g.lon * kRadToDeg, g.h};
  ++epochs_;
}

void KmlTrackWriter::flush_segment() {
  const StatusStyle& s = style_of(status_);
  f_->printf("<Placemark><name>%s</name><styleUrl>#%s</styleUrl>\n<gx:Track>\n", s.name, s.id);
  for (int i = 0; i < n_; ++i) {
    const GpsTime& t = seg_[static_cast<size_t>(i)].t;
    const GpsTime r = GpsTime::from_seconds(t.sec(), std::round(t.frac() * 1000.0) / 1000.0);
    const CalendarTime c = utc_from_gpst(r);
    long ms = std::lround(c.second * 1000.0);
    if (ms >= 60000) ms = 59999;  // a leap second: xsd:dateTime has no second 60
    f_->printf("<when>%04d-%02d-%02dT%02d:%02d:%02ld.%03ldZ</when>\n", c.year, c.month, c.day, c.hour, c.minute, ms / 1000, ms % 1000);
  }
  for (int i = 0; i < n_; ++i) {
    const Point& p = seg_[static_cast<size_t>(i)];
    f_->printf("<gx:coord>%.9f %.9f %.4f</gx:coord>\n", p.lon_deg, p.lat_deg, p.h_m);
  }
  f_->write("</gx:Track>\n</Placemark>\n");
  ++segments_;
}

void KmlTrackWriter::close() {
  if (!f_) return;
  if (n_ > (carried_ ? 1 : 0)) flush_segment();
  n_ = 0;
  f_->write("</Folder>\n</Document>\n</kml>\n");
  f_->close();
  f_.reset();
}

}  // namespace gilnav
