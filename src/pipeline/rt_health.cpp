#include "rt_health.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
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
  put("{\"wall_s\":%.3f,", wall_s);
  if (filter_time) put("\"gps_week\":%d,\"tow_s\":%.3f,", filter_time->week(), filter_time->tow());
  else put("%s", "\"gps_week\":null,\"tow_s\":null,");
  put("\"rss_mb\":%.1f,\"sensors\":{", current_rss_mb());
  for (size_t i = 0; i < channels.size(); ++i) {
    RtChannel& c = *channels[i];
    const RtSensorReport& r = c.report;
    put("%s\"%s\":{\"fill\":%zu,\"capacity\":%zu,\"received\":%ld,\"fed\":%ld,\"dropped\":%ld,\"late\":%ld,"
        "\"deadline_misses\":%ld,\"producer_waits\":%ld,\"silent\":%s,\"done\":%s,"
        "\"latency_ms\":{\"n\":%lld,\"p50\":%.3f,\"p99\":%.3f,\"max\":%.3f}}",
        i ? "," : "", c.name(), c.size(), c.capacity(), r.received, r.fed, r.dropped, r.late, r.deadline_misses, r.producer_waits,
        c.silent ? "true" : "false", c.done ? "true" : "false", static_cast<long long>(c.window.count()), c.window.quantile_ms(0.5),
        c.window.quantile_ms(0.99), c.window.max_ms());
    c.window.clear();
  }
  put("%s", "}}\n");
  if (n >= sizeof(buf_)) {  // cannot happen with four sensors; keep the line valid JSON if it ever does
    n = static_cast<size_t>(std::snprintf(buf_, sizeof(buf_), "{\"wall_s\":%.3f,\"truncated\":true}\n", wall_s));
  }
  if (std::fwrite(buf_, 1, n, f_) != n || std::fflush(f_) != 0) ++failures_;
  ++lines_;
}

}  // namespace gilnav
