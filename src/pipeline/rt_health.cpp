#include "rt_health.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "gilnav/core/error.hpp"

namespace gilnav {

double current_rss_mb() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0.0;
  char b[128];
  const ssize_t n = ::read(fd, b, sizeof(b) - 1);
  ::close(fd);
  if (n <= 0) return 0.0;
  b[n] = '\0';
  char* e = nullptr;
  std::strtol(b, &e, 10);  // total pages
  const long resident = std::strtol(e, nullptr, 10);
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peak_rss_mb() {
  struct rusage u {};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

RtHealthLog::RtHealthLog(const std::string& path) {
  if (path.empty()) return;
  if (path == "-") {
    f_ = stderr;
    return;
  }
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw Error("cannot open the health log '" + path + "' for writing (" + std::strerror(errno) + ")");
  own_ = true;
  std::setvbuf(f_, iobuf_, _IOFBF, sizeof(iobuf_));  // stdio would allocate its buffer at the first line
}

RtHealthLog::~RtHealthLog() {
  if (own_ && f_) std::fclose(f_);
}

void RtHealthLog::write(double wall_s, const GpsTime* filter_time, const std::vector<RtChannel*>& channels) {
  if (!f_) {
    for (auto* c : channels) c->window.clear();
    return;
  }
  size_t n = 0;
  auto put = [&](const char* fmt, auto... args) {
    if (n >= sizeof(buf_)) return;
    const int k = std::snprintf(buf_ + n, sizeof(buf_) - n, fmt, args...);
    if (k > 0) n += static_cast<size_t>(k);
  };
  // Printed values are kept to a few digits: glibc's printf allocates a scratch buffer for a double of
  // hundreds of digits (a latency quantile of an empty or overflowing histogram, say), and this runs on
  // the estimator thread, which allocates nothing once warm.
  // Doubles are written as integers (glibc's floating-point printf may take a scratch buffer from the heap).
  struct Fixed {
    char s[32];
  };
  auto lim = [](double v, int decimals = 3) {
    Fixed f;
    const double c = std::isfinite(v) ? std::max(-1e9, std::min(1e9, v)) : -1.0;
    const long long scale = decimals == 1 ? 10 : 1000;
    const long long q = std::llround(std::abs(c) * static_cast<double>(scale));
    std::snprintf(f.s, sizeof(f.s), decimals == 1 ? "%s%lld.%01lld" : "%s%lld.%03lld", c < 0 ? "-" : "", q / scale, q % scale);
    return f;
  };
  put("{\"wall_s\":%s,", lim(wall_s).s);
  if (filter_time) put("\"gps_week\":%d,\"tow_s\":%s,", filter_time->week(), lim(filter_time->tow()).s);
  else put("%s", "\"gps_week\":null,\"tow_s\":null,");
  put("\"rss_mb\":%s,\"sensors\":{", lim(current_rss_mb(), 1).s);
  for (size_t i = 0; i < channels.size(); ++i) {
    RtChannel& c = *channels[i];
    const RtSensorReport& r = c.report;
    // Few conversions per call: since Ceres (and its LAPACK) joined the link, glibc's snprintf took a
    // scratch buffer from the heap for the one 22-conversion line this was (seen with GILNAV_ALLOC_TRAP;
    // most likely a printf extension registered in the process sends formats through glibc's positional
    // path, whose table of conversions outgrows its stack buffer). Short formats stay on the stack.
    put("%s\"%s\":{\"fill\":%zu,\"capacity\":%zu,", i ? "," : "", c.name(), c.size(), c.capacity());
    put("\"received\":%ld,\"fed\":%ld,\"dropped\":%ld,\"late\":%ld,", r.received, r.fed, r.dropped, r.late);
    put("\"deadline_misses\":%ld,\"producer_waits\":%ld,\"silent\":%s,\"done\":%s,", r.deadline_misses, r.producer_waits,
        c.silent ? "true" : "false", c.done ? "true" : "false");
    put("\"latency_ms\":{\"n\":%lld,\"p50\":%s,\"p99\":%s,\"max\":%s}}", static_cast<long long>(c.window.count()),
        lim(c.window.quantile_ms(0.5)).s, lim(c.window.quantile_ms(0.99)).s, lim(c.window.max_ms()).s);
    c.window.clear();
  }
  put("%s", "}}\n");
  if (n >= sizeof(buf_)) {  // cannot happen with four sensors; keep the line valid JSON if it ever does
    n = static_cast<size_t>(std::snprintf(buf_, sizeof(buf_), "{\"wall_s\":%s,\"truncated\":true}\n", lim(wall_s).s));
  }
  if (std::fwrite(buf_, 1, n, f_) != n || std::fflush(f_) != 0) ++failures_;
  ++lines_;
}

}  // namespace gilnav
