#include "gilnav/io/rtklib_pos_writer.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/output_file.hpp"

namespace gilnav {

RtklibPosWriter::RtklibPosWriter(const std::string& path, TimeForm form, bool velocity, const std::string& description)
    : f_(std::make_unique<OutputFile>(path)), path_(path), form_(form), velocity_(velocity) {
  f_->write("% program   : gilnav 0.1.0\n");
  f_->printf("%% run       : %s\n", description.c_str());
  f_->write("% elev mask : -\n% ionos opt : -\n% tropo opt : -\n% ephemeris : -\n%\n");
  f_->write("% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,7:dr,ns=# of satellites)\n");
  f_->write(form_ == TimeForm::Calendar ? "%  GPST                 " : "%  GPST          ");
  f_->write(" latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio");
  if (velocity_) f_->write("    vn(m/s)    ve(m/s)    vu(m/s)      sdvn      sdve      sdvu     sdvne     sdveu     sdvun");
  f_->write("\n");
}

RtklibPosWriter::~RtklibPosWriter() = default;

void RtklibPosWriter::write(const TrajectoryEpoch& e) {
  if (!f_) throw Error(path_ + ": write after close");
  // Rounded to the millisecond as a time, so that 59.9996 s is the next minute, not "60.000".
  const GpsTime t = GpsTime::from_seconds(e.t.sec(), std::round(e.t.frac() * 1000.0) / 1000.0);
  if (form_ == TimeForm::Calendar) {
    const CalendarTime c = calendar_from_gpst(t);
    const long ms = std::lround(c.second * 1000.0);
    f_->printf("%04d/%02d/%02d %02d:%02d:%02ld.%03ld", c.year, c.month, c.day, c.hour, c.minute, ms / 1000, ms % 1000);
  } else {
    f_->printf("%4d %10.3f", t.week(), t.tow());
  }
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  const int q = e.status == SolutionStatus::Unknown ? 5 : static_cast<int>(e.status);
  const Eigen::Vector3d sd = e.sd_enu ? *e.sd_enu : Eigen::Vector3d::Zero();
  f_->printf(" %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f", g.lat * kRadToDeg, g.lon * kRadToDeg, g.h,
             q, e.num_sats < 0 ? 0 : e.num_sats, sd.y(), sd.x(), sd.z(), 0.0, 0.0, 0.0, 0.0, 0.0);
  if (velocity_) {
    Eigen::Vector3d v_enu = Eigen::Vector3d::Zero();
    if (e.v_ecef) v_enu = R_enu_ecef(g.lat, g.lon) * *e.v_ecef;
    const Eigen::Vector3d sv = e.sd_v_enu ? *e.sd_v_enu : Eigen::Vector3d::Zero();
    f_->printf(" %10.5f %10.5f %10.5f %9.5f %9.5f %9.5f %9.5f %9.5f %9.5f", v_enu.y(), v_enu.x(), v_enu.z(), sv.y(), sv.x(), sv.z(), 0.0,
               0.0, 0.0);
  }
  f_->write("\n");
  ++rows_;
}

void RtklibPosWriter::close() {
  if (f_) f_->close();
  f_.reset();
}

}  // namespace gilnav
