// A text file being written, where every failure (cannot open, a full disk, an I/O error on close) is an
// Error naming the path and the system's reason, never a silently short file.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace gilnav {

class OutputFile {
 public:
  // Throws Error "cannot open 'path' for writing (reason)".
  explicit OutputFile(const std::string& path);
  // Closes without reporting (the file was abandoned: an exception is on its way).
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Formatted / raw output; throw Error "write failure in 'path' (reason)" at the first failed write.
  void printf(const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;
  void write(std::string_view text);
  // Hands what is buffered to the system (a file read while it grows, a serial device); throws as above.
  void flush();
  // Flushes and closes; throws Error as above when anything buffered cannot be written. Call it once the
  // file is complete: a file only destroyed was not checked.
  void close();
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(int err);
  FILE* f_ = nullptr;
  std::string path_;
};

// Flushes standard output; throws Error "cannot write to standard output (reason)" when that, or any
// earlier write to it, failed (stdout on a full disk or a closed pipe).
void flush_stdout_checked();
// Writes text to standard output and flushes it, throwing as above with the reason of the write that
// failed (a text longer than the stdio buffer fails in the write, not in the final flush).
void write_stdout_checked(std::string_view text);

}  // namespace gilnav
