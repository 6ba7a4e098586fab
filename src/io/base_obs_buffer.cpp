// The base station's epochs on demand; see base_obs_buffer.hpp.
#include "gilnav/io/base_obs_buffer.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"

namespace gilnav {

BaseObsBuffer::BaseObsBuffer(const std::string& path, double max_time_diff_s) : reader_(path), tol_s_(max_time_diff_s) {
  if (!(max_time_diff_s > 0.0) || !std::isfinite(max_time_diff_s))
    throw Error(strprintf("BaseObsBuffer(%s): the time tolerance must be > 0 s (got %g)", path.c_str(), max_time_diff_s));
}

std::vector<std::string> BaseObsBuffer::warnings() const {
  std::vector<std::string> w = reader_.warnings();
  w.insert(w.end(), warnings_.begin(), warnings_.end());
  return w;
}

bool BaseObsBuffer::advance() {
  while (!done_) {
    if (!reader_.next(next_)) {
      done_ = true;
      break;
    }
    if (next_.flag >= 2) continue;  // events (2-5), cycle-slip records (6)
    if (have_last_ && !(next_.time > last_)) {
      warnings_.push_back(reader_.path() + ":" + std::to_string(next_.line) + ": base epoch " + to_string(next_.time) +
                          (next_.time == last_ ? " repeats the previous one" : " goes back in time") + "; skipped");
      continue;
    }
    last_ = next_.time;
    have_last_ = true;
    ++epochs_read_;
    next_used_ = false;
    return have_next_ = true;
  }
  return have_next_ = false;
}

const ObsEpoch* BaseObsBuffer::at(const GpsTime& t) {
  if (!have_next_ && !done_) advance();
  // Pass over base epochs too early for t.
  while (have_next_ && next_.time - t < -tol_s_) {
    if (!next_used_) ++epochs_unused_;
    advance();
  }
  if (have_next_ && std::abs(next_.time - t) <= tol_s_) {
    next_used_ = true;
    ++epochs_matched_;
    return &next_;
  }
  ++epochs_missing_;
  return nullptr;
}

}  // namespace gilnav
