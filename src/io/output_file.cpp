#include "gilnav/io/output_file.hpp"

#include <cerrno>
#include <cstdarg>
#include <cstring>

#include "gilnav/core/error.hpp"

namespace gilnav {

OutputFile::OutputFile(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw Error("cannot open '" + path + "' for writing (" + std::strerror(errno) + ")");
}

OutputFile::~OutputFile() {
  if (f_) std::fclose(f_);
}

void OutputFile::fail(int err) {
  if (f_) {
    std::fclose(f_);
    f_ = nullptr;
  }
  throw Error("write failure in '" + path_ + "' (" + std::strerror(err != 0 ? err : EIO) + ")");
}

void OutputFile::printf(const char* fmt, ...) {
  if (!f_) throw Error("write to '" + path_ + "' after it was closed");
  errno = 0;
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vfprintf(f_, fmt, ap);
  va_end(ap);
  if (n < 0) fail(errno);
}

void OutputFile::write(std::string_view text) {
  if (!f_) throw Error("write to '" + path_ + "' after it was closed");
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size()) fail(errno);
}

void OutputFile::flush() {
  if (!f_) throw Error("write to '" + path_ + "' after it was closed");
  errno = 0;
  if (std::fflush(f_) != 0) fail(errno);
}

void OutputFile::close() {
  if (!f_) return;
  errno = 0;
  const bool flushed = std::fflush(f_) == 0 && !std::ferror(f_);
  const int err = errno;
  FILE* f = f_;
  f_ = nullptr;
  const bool closed = std::fclose(f) == 0;
  if (!flushed || !closed) {
    const int e = err != 0 ? err : errno;
    throw Error("write failure in '" + path_ + "' (" + std::strerror(e != 0 ? e : EIO) + ")");
  }
}

void flush_stdout_checked() {
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    const int e = errno != 0 ? errno : EIO;
    throw Error(std::string("cannot write to standard output (") + std::strerror(e) + ")");
  }
}

void write_stdout_checked(std::string_view text) {
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size()) {
    const int e = errno != 0 ? errno : EIO;
    throw Error(std::string("cannot write to standard output (") + std::strerror(e) + ")");
  }
  flush_stdout_checked();
}

}  // namespace gilnav
