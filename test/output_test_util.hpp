// Synthetic solutions for the output tests: a vehicle driving a gentle curve, with velocity, standard
// deviations and a status that changes along the way, and a RunConfig whose outputs a test chooses.
#pragma once

#include <arpa/inet.h>
#include <cmath>
#include <netinet/in.h>
#include <string>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

#include "gilnav/core/config.hpp"
#include "gilnav/core/frames.hpp"
#include "gilnav/io/trajectory.hpp"
#include "gilnav/pipeline/run_config.hpp"

namespace gilnav::test {

// Epoch i of a drive sampled at rate_hz from t0: speed 12 m/s, heading turning 2 deg/s from east,
// status PPP, then dead reckoning for epochs [dr_from, dr_to), single after that.
inline TrajectoryEpoch drive_epoch(int i, const GpsTime& t0, double rate_hz = 10.0, int dr_from = 40, int dr_to = 55) {
  const double t = i / rate_hz;
  const double lat0 = 22.3 * kDegToRad, lon0 = 114.17 * kDegToRad;
  const double heading = (90.0 - 2.0 * t) * kDegToRad;  // from north, clockwise
  // Arc of radius v / omega.
  const double v = 12.0, omega = -2.0 * kDegToRad;
  const double h0 = 90.0 * kDegToRad;
  const double e_m = v / omega * (std::cos(h0) - std::cos(heading));
  const double n_m = v / omega * (std::sin(heading) - std::sin(h0));
  const Eigen::Vector3d p0 = ecef_from_geodetic(Geodetic{lat0, lon0, 15.0});
  const Eigen::Matrix3d R = R_enu_ecef(lat0, lon0);  // ENU <- ECEF
  TrajectoryEpoch e;
  e.t = t0 + t;
  e.p_ecef = p0 + R.transpose() * Eigen::Vector3d(e_m, n_m, 0.01 * i);
  const Geodetic g = geodetic_from_ecef(e.p_ecef);
  e.v_ecef = R_enu_ecef(g.lat, g.lon).transpose() * Eigen::Vector3d(v * std::sin(heading), v * std::cos(heading), 0.01 * rate_hz);
  e.sd_enu = Eigen::Vector3d(0.3 + 0.001 * i, 0.4, 0.9);
  e.sd_v_enu = Eigen::Vector3d(0.05, 0.06, 0.07);
  e.status = i < dr_from ? SolutionStatus::Ppp : i < dr_to ? SolutionStatus::DeadReckoning : SolutionStatus::Single;
  e.num_sats = e.status == SolutionStatus::DeadReckoning ? 0 : 14;
  return e;
}

inline std::vector<TrajectoryEpoch> drive(int n, const GpsTime& t0, double rate_hz = 10.0) {
  std::vector<TrajectoryEpoch> v;
  for (int i = 0; i < n; ++i) v.push_back(drive_epoch(i, t0, rate_hz));
  return v;
}

// A RunConfig from YAML text (the keys a test sets; defaults for the rest).
inline RunConfig run_config(const std::string& yaml) {
  Config c = Config::from_string(yaml, "test.yaml");
  return RunConfig::load(c);
}

// A loopback TCP port free at the time of the call.
inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A UDP socket bound to a free loopback port (returned in port); -1 on failure.
inline int udp_receiver(int& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  port = ntohs(a.sin_port);
  return fd;
}

// A TCP client connected to a loopback port (rcvbuf > 0: its receive buffer set first); -1 on failure.
inline int connect_to(int port, int rcvbuf = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

inline size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

}  // namespace gilnav::test
