// Line-by-line reading of plain or gzip-compressed text files (zlib reads both transparently), with the
// 1-based number of the current line for error messages.
#pragma once

#include <memory>
#include <string>

namespace gilnav {

class TextFile {
 public:
  // Throws gilnav::Error naming the path when the file cannot be opened.
  explicit TextFile(const std::string& path);
  ~TextFile();
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;

  // Reads the next line without its line terminator ("\n" or "\r\n"); false at end of file.
  // Throws ParseError when the compressed stream is corrupt or truncated.
  bool getline(std::string& line);
  int line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  int line_number_ = 0;
};

// Whole file (decompressed when gzip) as one string. Throws like TextFile.
std::string read_text_file(const std::string& path);

// Writes (replaces) a file with `text`. Throws Error naming the path when it cannot be opened, written
// or closed (a full disk is an error, not a silently short file).
void write_text_file(const std::string& path, const std::string& text);

}  // namespace gilnav
