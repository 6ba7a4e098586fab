#include "gilnav/io/trajectory_writer.hpp"

#include <charconv>
#include <string_view>

#include <Eigen/Geometry>

#include "gilnav/core/error.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/output_file.hpp"

namespace gilnav {

TrajectoryColumns columns_of(const Trajectory& traj) {
  TrajectoryColumns c;
  c.sd_position = false;
  for (const auto& e : traj.epochs) {
    c.velocity |= e.v_ecef.has_value();
    c.attitude |= e.attitude.has_value();
    c.sd_position |= e.sd_enu.has_value();
    c.sd_velocity |= e.sd_v_enu.has_value();
    c.sd_attitude |= e.sd_att.has_value();
  }
  return c;
}

TrajectoryStreamWriter::TrajectoryStreamWriter(const std::string& path, Format format, const TrajectoryColumns& columns,
                                               const std::string& times_path, std::optional<Eigen::Vector3d> origin)
    : path_(path), format_(format), cols_(columns), f_(std::make_unique<OutputFile>(path)) {
  if (format_ == Format::Kitti) ft_ = std::make_unique<OutputFile>(times_path.empty() ? path + "_times" : times_path);
  if (format_ == Format::Csv) {
    f_->write("week,tow,x_ecef,y_ecef,z_ecef,lat_deg,lon_deg,h_m");
    if (cols_.velocity) f_->write(",vx_ecef,vy_ecef,vz_ecef");
    if (cols_.attitude) f_->write(",roll_deg,pitch_deg,heading_deg");
    if (cols_.sd_position) f_->write(",sd_e,sd_n,sd_u");
    if (cols_.sd_velocity) f_->write(",sd_ve,sd_vn,sd_vu");
    if (cols_.sd_attitude) f_->write(",sd_roll_deg,sd_pitch_deg,sd_heading_deg");
    f_->write(",status,num_sats\n");
  } else if (origin) {
    start_enu(*origin);
  }
}

TrajectoryStreamWriter::~TrajectoryStreamWriter() = default;

void TrajectoryStreamWriter::start_enu(const Eigen::Vector3d& o) {
  origin_ = o;
  const Geodetic g0 = geodetic_from_ecef(o);
  R_enu0_ecef_ = R_enu_ecef(g0.lat, g0.lon);
  if (format_ == Format::Tum) {
    f_->write("# gilnav TUM trajectory: t = GPST seconds since 1980-01-06, position/orientation of the body (FRD) in ENU\n");
    f_->printf("# origin_ecef %.4f %.4f %.4f lat_deg %.9f lon_deg %.9f h_m %.4f\n", o.x(), o.y(), o.z(), g0.lat * kRadToDeg,
               g0.lon * kRadToDeg, g0.h);
  } else {
    ft_->printf("# GPST seconds since 1980-01-06 of each pose line; ENU origin_ecef %.4f %.4f %.4f\n", o.x(), o.y(), o.z());
  }
}

namespace {

// One output line, formatted with std::to_chars (the exact, correctly rounded digits of printf's
// "%.Nf", at a fraction of its cost: printf's conversion was a third of a 100 Hz INS replay).
class Line {
 public:
  void fixed(double v, int precision) {
    const auto r = std::to_chars(p_, end(), v, std::chars_format::fixed, precision);
    if (r.ec == std::errc()) p_ = r.ptr;
  }
  void integer(int v) {
    const auto r = std::to_chars(p_, end(), v);
    if (r.ec == std::errc()) p_ = r.ptr;
  }
  void ch(char c) {
    if (p_ < end()) *p_++ = c;
  }
  void text(std::string_view t) {
    for (char c : t) ch(c);
  }
  // sep, then the three values (or three empty cells).
  void triple(const std::optional<Eigen::Vector3d>& v, double scale, int precision) {
    if (!v) {
      text(",,,");
      return;
    }
    for (int i = 0; i < 3; ++i) {
      ch(',');
      fixed((*v)[i] * scale, precision);
    }
  }
  std::string_view view() const { return std::string_view(buf_, static_cast<size_t>(p_ - buf_)); }

 private:
  char* end() { return buf_ + sizeof(buf_); }
  char buf_[1024];
  char* p_ = buf_;
};

}  // namespace

void TrajectoryStreamWriter::write(const TrajectoryEpoch& e) {
  if (!f_) throw Error(path_ + ": write after close");
  Line l;
  if (format_ == Format::Csv) {
    const Geodetic g = geodetic_from_ecef(e.p_ecef);
    l.integer(e.t.week());
    l.ch(',');
    l.fixed(e.t.tow(), 6);
    for (int i = 0; i < 3; ++i) {
      l.ch(',');
      l.fixed(e.p_ecef[i], 4);
    }
    l.ch(',');
    l.fixed(g.lat * kRadToDeg, 9);
    l.ch(',');
    l.fixed(g.lon * kRadToDeg, 9);
    l.ch(',');
    l.fixed(g.h, 4);
    if (cols_.velocity) l.triple(e.v_ecef, 1.0, 4);
    if (cols_.attitude) {
      std::optional<Eigen::Vector3d> a;
      if (e.attitude) a = Eigen::Vector3d(e.attitude->roll, e.attitude->pitch, e.attitude->heading);
      l.triple(a, kRadToDeg, 5);
    }
    if (cols_.sd_position) l.triple(e.sd_enu, 1.0, 4);
    if (cols_.sd_velocity) l.triple(e.sd_v_enu, 1.0, 4);
    if (cols_.sd_attitude) l.triple(e.sd_att, kRadToDeg, 5);
    l.ch(',');
    if (e.status != SolutionStatus::Unknown) l.integer(static_cast<int>(e.status));
    l.ch(',');
    l.integer(e.num_sats);
    l.ch('\n');
    f_->write(l.view());
  } else {
    if (!origin_) start_enu(e.p_ecef);
    const Eigen::Vector3d p = R_enu0_ecef_ * (e.p_ecef - *origin_);
    const Eigen::Matrix3d R = R_enu0_body(e, *origin_);
    if (format_ == Format::Tum) {
      const Eigen::Quaterniond q(R);
      l.fixed(e.t.to_double(), 6);
      for (int i = 0; i < 3; ++i) {
        l.ch(' ');
        l.fixed(p[i], 4);
      }
      for (double c : {q.x(), q.y(), q.z(), q.w()}) {
        l.ch(' ');
        l.fixed(c, 9);
      }
      l.ch('\n');
      f_->write(l.view());
    } else {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          if (r || c) l.ch(' ');
          l.fixed(R(r, c), 9);
        }
        l.ch(' ');
        l.fixed(p[r], 4);
      }
      l.ch('\n');
      f_->write(l.view());
      Line lt;
      lt.fixed(e.t.to_double(), 6);
      lt.ch('\n');
      ft_->write(lt.view());
    }
  }
  ++rows_;
}

void TrajectoryStreamWriter::close() {
  if (f_) f_->close();
  if (ft_) ft_->close();
  f_.reset();
  ft_.reset();
}

}  // namespace gilnav
