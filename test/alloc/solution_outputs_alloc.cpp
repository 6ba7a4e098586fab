// SolutionOutputs::publish allocates nothing once warm (the real-time loop calls it on its estimator
// thread). A binary of its own: it replaces the global operator new with a counting one, which the
// other tests need not carry.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <atomic>
#include <cstdlib>
#include <netinet/in.h>
#include <new>
#include <sys/socket.h>
#include <unistd.h>

#include "../output_test_util.hpp"
#include "../test_util.hpp"
#include "gilnav/pipeline/solution_outputs.hpp"

namespace {
thread_local bool counting = false;
std::atomic<long> allocations{0};
void* counted_alloc(std::size_t n) {
  if (counting) ++allocations;
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace gilnav;

TEST(SolutionOutputsAllocation, PublishAllocatesNothingOnceWarm) {
  const auto d = test::temp_dir("outputs_alloc");
  // Every output: the trajectory files, .pos, .kml, NMEA to a file, to UDP and to a TCP client.
  int udp_port = 0;
  const int rx = test::udp_receiver(udp_port);
  ASSERT_GE(rx, 0);
  const RunConfig cfg = test::run_config("output:\n  trajectory_formats: [tum, kitti, pos, kml]\n  kml_interval_s: 0\n  nmea: ['file:" +
                                         (d / "o.nmea").string() + "', 'tcp:127.0.0.1:0', 'udp:127.0.0.1:" +
                                         std::to_string(udp_port) + "']\n  nmea_rate_hz: 100\n");
  TrajectoryColumns cols;
  cols.velocity = cols.sd_velocity = cols.attitude = cols.sd_attitude = true;
  SolutionOutputs o(cfg, d.string(), cols);
  const int client = test::connect_to(o.nmea_outputs().at(1)->port());
  ASSERT_GE(client, 0);
  std::vector<TrajectoryEpoch> epochs = test::drive(2600, test::gpst(2024, 3, 10, 6, 0, 0.0), 10.0);
  for (auto& e : epochs) {
    e.attitude = Euler{0.01, 0.02, 1.0};
    e.sd_att = Eigen::Vector3d(0.001, 0.001, 0.01);
  }
  // Warm-up: the first epoch of every output, the KML's first segments (status changes at 40 and 55,
  // the segment buffer full at 256), the TCP client accepted.
  for (int i = 0; i < 600; ++i) o.publish(epochs[static_cast<size_t>(i)]);
  char buf[65536];
  allocations = 0;
  counting = true;
  for (size_t i = 600; i < epochs.size(); ++i) {
    o.publish(epochs[i]);
    if (i % 50 == 0) {
      counting = false;  // the test's own reads (not the code under test)
      while (::recv(client, buf, sizeof buf, MSG_DONTWAIT) > 0) {
      }
      while (::recv(rx, buf, sizeof buf, MSG_DONTWAIT) > 0) {
      }
      counting = true;
    }
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0) << "allocations in 2000 warm publish() calls";
  o.close();
  EXPECT_EQ(o.rows(), 2600);
  EXPECT_EQ(o.nmea_outputs().at(1)->stats().clients_connected, 1);
  EXPECT_GT(o.nmea_outputs().at(1)->stats().sentences_written, 4 * 2000);
  ::close(client);
  ::close(rx);
  // The counter counts: a std::string that outgrows its small buffer is one allocation.
  counting = true;
  std::string big(100, 'x');
  counting = false;
  EXPECT_EQ(allocations.load(), 1);
}
