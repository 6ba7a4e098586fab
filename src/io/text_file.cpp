#include "gilnav/io/text_file.hpp"

#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "gilnav/core/error.hpp"

namespace gilnav {

struct TextFile::Impl {
  gzFile gz = nullptr;
  std::vector<char> buf = std::vector<char>(1 << 16);
  size_t pos = 0;
  size_t len = 0;
  bool eof = false;
};

TextFile::TextFile(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  impl_->gz = gzopen(path.c_str(), "rb");
  if (!impl_->gz) throw Error(path + ": cannot open file (" + std::strerror(errno) + ")");
  gzbuffer(impl_->gz, 1 << 17);
}

TextFile::~TextFile() {
  if (impl_ && impl_->gz) gzclose(impl_->gz);
}

bool TextFile::getline(std::string& line) {
  line.clear();
  Impl& s = *impl_;
  bool any = false;
  for (;;) {
    if (s.pos == s.len) {
      if (s.eof) break;
      const int n = gzread(s.gz, s.buf.data(), static_cast<unsigned>(s.buf.size()));
      if (n < 0) {
        int err = 0;
        const char* msg = gzerror(s.gz, &err);
        throw ParseError(path_, line_number_ + 1, std::string("corrupt compressed data: ") + msg);
      }
      if (n == 0) {
        int err = 0;
        gzerror(s.gz, &err);
        // zlib reports a stream cut short as Z_BUF_ERROR at end of input.
        if (err == Z_BUF_ERROR) throw ParseError(path_, line_number_ + 1, "truncated compressed file");
        s.eof = true;
        break;
      }
      s.pos = 0;
      s.len = static_cast<size_t>(n);
    }
    const char* start = s.buf.data() + s.pos;
    const void* nl = std::memchr(start, '\n', s.len - s.pos);
    if (nl) {
      const size_t k = static_cast<const char*>(nl) - start;
      line.append(start, k);
      s.pos += k + 1;
      any = true;
      break;
    }
    line.append(start, s.len - s.pos);
    s.pos = s.len;
    any = true;
  }
  if (!any) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  ++line_number_;
  return true;
}

std::string read_text_file(const std::string& path) {
  TextFile f(path);
  std::string all, line;
  while (f.getline(line)) {
    all += line;
    all += '\n';
  }
  return all;
}

void write_text_file(const std::string& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error("cannot open '" + path + "' for writing (" + std::strerror(errno) + ")");
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) throw Error("write failure in '" + path + "'");
}

}  // namespace gilnav
