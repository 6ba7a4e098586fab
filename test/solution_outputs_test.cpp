// The outputs of a run (pipeline/solution_outputs.hpp and the io writers under it): the RTKLIB .pos
// round trip through our reader, a KML that is complete and well formed, NMEA decimation, the byte
// outputs by URI (bad URIs are config errors naming output.nmea), a TCP server that never blocks on a
// stalled client and closes it, clients that go away, UDP datagrams.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <atomic>
#include <chrono>
#include <cstring>
#include <netinet/in.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

#include "gilnav/core/error.hpp"
#include "gilnav/io/byte_output.hpp"
#include "gilnav/io/kml_writer.hpp"
#include "gilnav/io/nmea.hpp"
#include "gilnav/io/rtklib_pos_writer.hpp"
#include "gilnav/pipeline/solution_outputs.hpp"
#include "output_test_util.hpp"
#include "test_util.hpp"

using namespace gilnav;
using test::drive;
using test::connect_to;
using test::count_of;
using test::run_config;

namespace {

// Crosses a whole minute and hour in GPST. Built during static initialisation on purpose: the KML test
// checks its date (core/time.cpp once had a dynamically initialised constant that made it 3657 days late).
const GpsTime kT0 = test::gpst(2024, 3, 10, 6, 59, 59.9);

// Every line of `text` a complete sentence with a correct checksum.
void expect_whole_sentences(const std::string& text) {
  size_t start = 0, n = 0;
  while (start < text.size()) {
    const size_t end = text.find("\r\n", start);
    ASSERT_NE(end, std::string::npos) << "a sentence cut off at byte " << start;
    const std::string s = text.substr(start, end - start);
    ASSERT_GE(s.size(), 4u);
    ASSERT_EQ(s[0], '$') << s;
    const size_t star = s.find('*');
    ASSERT_EQ(star, s.size() - 3) << s;
    EXPECT_EQ(std::strtoul(s.substr(star + 1).c_str(), nullptr, 16), nmea_checksum(s.substr(1, star - 1))) << s;
    start = end + 2;
    ++n;
  }
  EXPECT_GT(n, 0u);
}

}  // namespace

// ---- RTKLIB .pos ----

TEST(SolutionOutputs, PosRoundTripThroughOurReader) {
  const auto d = test::temp_dir("pos_roundtrip");
  const auto epochs = drive(120, kT0, 20.0);
  for (const auto form : {RtklibPosWriter::TimeForm::Calendar, RtklibPosWriter::TimeForm::WeekTow}) {
    for (const bool velocity : {false, true}) {
      const std::string path = (d / ("t" + std::to_string(static_cast<int>(form)) + std::to_string(velocity) + ".pos")).string();
      RtklibPosWriter w(path, form, velocity, "test");
      for (const auto& e : epochs) w.write(e);
      w.close();
      EXPECT_EQ(w.rows(), 120);
      const Trajectory back = read_rtklib_pos(path);
      ASSERT_EQ(back.epochs.size(), epochs.size()) << path;
      EXPECT_TRUE(back.warnings.empty()) << test::join_lines(back.warnings);
      for (size_t i = 0; i < epochs.size(); ++i) {
        const TrajectoryEpoch &a = epochs[i], &b = back.epochs[i];
        // Printed precision: 1 ms, 1e-9 deg (0.11 mm), 0.1 mm height, 0.1 mm sigmas, 1e-5 m/s.
        EXPECT_NEAR(b.t - a.t, 0.0, 0.0005 + 1e-9) << i;
        EXPECT_LT((b.p_ecef - a.p_ecef).norm(), 2.5e-4) << i;
        EXPECT_EQ(b.status, a.status) << i;
        EXPECT_EQ(b.num_sats, a.num_sats) << i;
        ASSERT_TRUE(b.sd_enu) << i;
        EXPECT_LT((*b.sd_enu - *a.sd_enu).cwiseAbs().maxCoeff(), 0.51e-4) << i;
        EXPECT_EQ(b.v_ecef.has_value(), velocity) << i;
        if (velocity) {
          EXPECT_LT((*b.v_ecef - *a.v_ecef).norm(), 1e-5) << i;
          ASSERT_TRUE(b.sd_v_enu) << i;
          EXPECT_LT((*b.sd_v_enu - *a.sd_v_enu).cwiseAbs().maxCoeff(), 0.51e-5) << i;
        }
      }
    }
  }
}

// ---- KML ----

TEST(SolutionOutputs, KmlTrackIsCompleteSegmentedByStatusAndWellFormed) {
  const auto d = test::temp_dir("kml");
  const std::string path = (d / "t.kml").string();
  const int n = KmlTrackWriter::kSegmentPoints + 200;  // PPP 40, DR 15, then single: one full segment split
  {
    KmlTrackWriter w(path, "a <test> & more");
    for (const auto& e : drive(n, kT0)) w.write(e);
    w.close();
    EXPECT_EQ(w.epochs(), n);
    // PPP, DR, then single split at the buffer size: 40 + 15 + (n - 55) points.
    EXPECT_EQ(w.segments(), 4);
    const std::string k = test::read_file(path);
    EXPECT_EQ(count_of(k, "<when>"), static_cast<size_t>(n + w.segments() - 1));  // each later segment repeats one point
    EXPECT_EQ(count_of(k, "<gx:coord>"), count_of(k, "<when>"));
    EXPECT_EQ(count_of(k, "<Placemark>"), 4u);
    EXPECT_EQ(count_of(k, "<styleUrl>#q6</styleUrl>"), 1u);  // ppp
    EXPECT_EQ(count_of(k, "<styleUrl>#q7</styleUrl>"), 1u);  // dead reckoning
    EXPECT_EQ(count_of(k, "<styleUrl>#q5</styleUrl>"), 2u);  // single
    EXPECT_NE(k.find("<name>a &lt;test&gt; &amp; more</name>"), std::string::npos);
    EXPECT_NE(k.find("<when>2024-03-10T06:59:41.900Z</when>"), std::string::npos) << "UTC = GPST - 18 s";
    EXPECT_EQ(k.substr(k.size() - 7), "</kml>\n");
  }
  // An independent XML parser reads it (Debian's python3; skipped where absent).
  const test::RunResult r = test::run("/usr/bin/python3 -c 'import sys, xml.dom.minidom as m; d = m.parse(sys.argv[1]); "
                                      "print(len(d.getElementsByTagName(\"gx:coord\")))' " + path);
  if (r.status == 127 || r.out.find("No such file") != std::string::npos) GTEST_SKIP() << "/usr/bin/python3 absent";
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(std::stoi(r.out), n + 3) << r.out;
}

TEST(SolutionOutputs, KmlClosedByTheDestructorIsComplete) {
  const auto d = test::temp_dir("kml_dtor");
  const std::string path = (d / "t.kml").string();
  {
    KmlTrackWriter w(path, "x");
    for (const auto& e : drive(30, kT0)) w.write(e);
  }
  EXPECT_EQ(test::read_file(path).find("</kml>"), std::string::npos) << "only close() completes the file";
  const RunConfig cfg = run_config("output:\n  trajectory_formats: [kml]\n  kml_interval_s: 0\n");
  {
    SolutionOutputs o(cfg, d.string(), TrajectoryColumns{});
    for (const auto& e : drive(30, kT0)) o.publish(e);
  }  // a run that stopped without close(): the destructor completes it
  const std::string k = test::read_file(d / "trajectory.kml");
  EXPECT_EQ(count_of(k, "<when>"), 30u);
  EXPECT_EQ(k.substr(k.size() - 7), "</kml>\n");
}

// ---- SolutionOutputs ----

TEST(SolutionOutputs, EveryFormatAndDecimatedNmea) {
  const auto d = test::temp_dir("outputs_all");
  const std::string nmea = (d / "o.nmea").string();
  const RunConfig cfg = run_config("output:\n  trajectory_formats: [tum, kitti, pos, kml]\n  kml_interval_s: 0.5\n  nmea: [file:" + nmea +
                                   "]\n  nmea_rate_hz: 2\n  nmea_sentences: [GGA, RMC]\n  nmea_talker: GP\n");
  TrajectoryColumns cols;
  cols.velocity = cols.sd_velocity = true;
  SolutionOutputs o(cfg, d.string(), cols);
  const auto epochs = drive(100, kT0);  // 10 Hz for 10 s from x.9 s
  for (const auto& e : epochs) o.publish(e);
  o.close();
  o.close();  // again: nothing
  EXPECT_EQ(o.rows(), 100);
  EXPECT_EQ(*o.first(), epochs.front().t);
  EXPECT_EQ(*o.last(), epochs.back().t);
  for (const char* f : {"trajectory.csv", "trajectory.tum", "trajectory.kitti", "trajectory.kitti_times", "trajectory.pos", "trajectory.kml"})
    EXPECT_TRUE(std::filesystem::exists(d / f)) << f;
  // 2 Hz on the data-time grid: 59.9 opens one half second, then every 0.5 s: 21 sets of 2 sentences.
  const std::string text = test::read_file(nmea);
  expect_whole_sentences(text);
  EXPECT_EQ(count_of(text, "$GPGGA,"), 21u);
  EXPECT_EQ(count_of(text, "$GPRMC,"), 21u);
  EXPECT_EQ(count_of(text, "GST"), 0u);
  EXPECT_NE(text.find("$GPGGA,065942.00,"), std::string::npos) << text.substr(0, 400);  // 07:00:00.0 GPST, on the grid
  EXPECT_NE(text.find("$GPGGA,065942.50,"), std::string::npos);
  EXPECT_EQ(text.find("$GPGGA,065942.10,"), std::string::npos);
  const auto rep = o.report();
  ASSERT_EQ(rep.size(), 6u);  // csv, tum, kitti, pos, kml, nmea
  EXPECT_EQ(rep[0].format, "csv");
  EXPECT_EQ(rep[0].records, 100);
  EXPECT_EQ(rep[3].format, "pos");
  EXPECT_EQ(rep[3].records, 100);
  EXPECT_EQ(rep[4].format, "kml");
  EXPECT_EQ(rep[4].records, 21);
  ASSERT_TRUE(rep[5].stream);
  EXPECT_EQ(rep[5].stream->sentences_written, 42);
  EXPECT_EQ(rep[5].stream->sentences_dropped, 0);
  EXPECT_EQ(rep[5].stream->bytes_written, static_cast<long long>(text.size()));
}

TEST(SolutionOutputs, BadOutputSettingsAreConfigErrorsNamingTheKey) {
  for (const std::string uri : {"bogus", "tcp:", "tcp:70000", "tcp:12a", "udp:localhost", "udp:host:0", "ftp:x", "file:", "tcp::5"}) {
    try {
      run_config("output:\n  nmea: ['" + uri + "']\n");
      ADD_FAILURE() << uri << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "output.nmea") << uri;
      EXPECT_NE(std::string(e.what()).find("'" + uri + "'"), std::string::npos) << e.what();
    }
  }
  for (const std::string uri : {"-", "file:x.nmea", "tcp:0", "tcp:127.0.0.1:2947", "udp:127.0.0.1:10110"})
    EXPECT_NO_THROW(run_config("output:\n  nmea: ['" + uri + "']\n")) << uri;
  EXPECT_THROW(run_config("output:\n  nmea_sentences: [GGA, GSV]\n"), ConfigError);
  EXPECT_THROW(run_config("output:\n  nmea_talker: gn\n"), ConfigError);
  EXPECT_THROW(run_config("output:\n  nmea_rate_hz: 0\n"), ConfigError);
  EXPECT_THROW(run_config("output:\n  pos_time: gps\n"), ConfigError);
  EXPECT_THROW(run_config("output:\n  trajectory_formats: [gpx]\n"), ConfigError);
  // A port that cannot be had is an Error naming the key and the URI when the outputs open.
  auto first = open_byte_output("tcp:127.0.0.1:0", ByteOutputOptions{}, "output.nmea");
  const std::string taken = "tcp:127.0.0.1:" + std::to_string(first->port());
  try {
    SolutionOutputs o(run_config("output:\n  trajectory_formats: []\n  nmea: ['" + taken + "']\n"), test::temp_dir("taken").string(),
                      TrajectoryColumns{});
    ADD_FAILURE() << "no error for a port in use";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("output.nmea"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(taken), std::string::npos) << e.what();
  }
}

TEST(SolutionOutputs, NmeaFileOnAFullDiskIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "/dev/full absent";
  SolutionOutputs o(run_config("output:\n  trajectory_formats: []\n  nmea: ['file:/dev/full']\n"), test::temp_dir("nmea_full").string(),
                    TrajectoryColumns{});
  try {
    o.publish(drive(1, kT0)[0]);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

// ---- TCP and UDP ----

TEST(SolutionOutputs, StalledTcpClientIsDroppedThenClosedWithoutBlocking) {
  const RunConfig cfg = run_config("output:\n  trajectory_formats: []\n  nmea: ['tcp:127.0.0.1:0']\n  nmea_rate_hz: 1000\n"
                                   "  nmea_tcp_stall_s: 0.3\n");
  SolutionOutputs o(cfg, test::temp_dir("tcp_stall").string(), TrajectoryColumns{});
  const ByteOutput& out = *o.nmea_outputs().at(0);
  ASSERT_GT(out.port(), 0);
  // A client that reads everything, and one that connects and never reads (small receive buffer).
  const int reader = connect_to(out.port());
  ASSERT_GE(reader, 0);
  const int staller = connect_to(out.port(), 4096);
  ASSERT_GE(staller, 0);
  std::string received;
  std::atomic<bool> stop{false};
  std::thread rt([&] {
    char buf[4096];
    while (!stop) {
      const ssize_t r = ::recv(reader, buf, sizeof buf, MSG_DONTWAIT);
      if (r > 0) received.append(buf, static_cast<size_t>(r));
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  double worst_publish_s = 0.0;
  int i = 0;
  while (out.stats().clients_closed_stalled == 0 && Clock::now() - start < std::chrono::seconds(30)) {
    const auto t = Clock::now();
    o.publish(test::drive_epoch(i++, kT0, 1000.0));
    worst_publish_s = std::max(worst_publish_s, std::chrono::duration<double>(Clock::now() - t).count());
    if (out.stats().sentences_dropped > 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let the reader keep up
  }
  const ByteOutputStats st = out.stats();
  EXPECT_EQ(st.clients_connected, 2);
  EXPECT_EQ(st.clients_closed_stalled, 1) << "after " << i << " epochs";
  EXPECT_GT(st.sentences_dropped, 0);
  EXPECT_LT(worst_publish_s, 0.5) << "publish blocked";
  // The reading client got whole sentences throughout and is still served.
  for (int k = 0; k < 20; ++k) {
    o.publish(test::drive_epoch(i++, kT0, 1000.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop = true;
  rt.join();
  EXPECT_EQ(out.stats().clients_now, 1);
  expect_whole_sentences(received);
  o.close();
  ::close(reader);
  ::close(staller);
  const auto rep = o.report();
  ASSERT_EQ(rep.size(), 2u);
  EXPECT_EQ(rep[1].stream->clients_closed_stalled, 1);
}

TEST(SolutionOutputs, TcpClientsThatGoAwayAndClientsBeyondTheMaximum) {
  const RunConfig cfg = run_config("output:\n  trajectory_formats: []\n  nmea: ['tcp:127.0.0.1:0']\n  nmea_rate_hz: 1000\n"
                                   "  nmea_tcp_max_clients: 1\n");
  SolutionOutputs o(cfg, test::temp_dir("tcp_gone").string(), TrajectoryColumns{});
  const ByteOutput& out = *o.nmea_outputs().at(0);
  const int c1 = connect_to(out.port());
  ASSERT_GE(c1, 0);
  o.publish(test::drive_epoch(0, kT0, 1000.0));
  EXPECT_EQ(out.stats().clients_connected, 1);
  const int c2 = connect_to(out.port());  // beyond the maximum of 1: refused at the next message
  ASSERT_GE(c2, 0);
  o.publish(test::drive_epoch(1, kT0, 1000.0));
  EXPECT_EQ(out.stats().clients_refused, 1);
  ::close(c1);  // goes away: its socket closed at a following message, no SIGPIPE
  for (int i = 2; i < 50 && out.stats().clients_closed_gone == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    o.publish(test::drive_epoch(i, kT0, 1000.0));
  }
  EXPECT_EQ(out.stats().clients_closed_gone, 1);
  EXPECT_EQ(out.stats().clients_now, 0);
  EXPECT_EQ(out.stats().sentences_written, 8);  // two epochs of four sentences to the first client
  ::close(c2);
  o.close();
}

TEST(SolutionOutputs, UdpSendsOneSentencePerDatagram) {
  int port = 0;
  const int rx = test::udp_receiver(port);
  ASSERT_GE(rx, 0);
  const std::string uri = "udp:127.0.0.1:" + std::to_string(port);
  SolutionOutputs o(run_config("output:\n  trajectory_formats: []\n  nmea: ['" + uri + "']\n  nmea_rate_hz: 1000\n"),
                    test::temp_dir("udp").string(), TrajectoryColumns{});
  for (int i = 0; i < 3; ++i) o.publish(test::drive_epoch(i, kT0, 100.0));
  o.close();
  std::vector<std::string> got;
  char buf[2048];
  for (;;) {
    const ssize_t r = ::recv(rx, buf, sizeof buf, MSG_DONTWAIT);
    if (r <= 0) break;
    got.emplace_back(buf, static_cast<size_t>(r));
  }
  ::close(rx);
  ASSERT_EQ(got.size(), 12u);
  for (const auto& g : got) {
    EXPECT_EQ(count_of(g, "\r\n"), 1u) << g;
    expect_whole_sentences(g);
  }
  EXPECT_EQ(got[0].substr(0, 7), "$GNGGA,");
  EXPECT_EQ(got[3].substr(0, 7), "$GNVTG,");
  EXPECT_EQ(o.report().at(1).stream->sentences_written, 12);
}
