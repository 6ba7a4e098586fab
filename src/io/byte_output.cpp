// The file, standard-output and UDP forms of ByteOutput, and the URI parser (the TCP server is in
// tcp_server_output.cpp).
#include "gilnav/io/byte_output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <netdb.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include "gilnav/core/error.hpp"
#include "gilnav/io/output_file.hpp"
#include "tcp_server_output.hpp"

namespace gilnav {
namespace {

bool parse_port(const std::string& s, int& port) {
  if (s.empty() || s.size() > 5) return false;
  int p = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    p = p * 10 + (c - '0');
  }
  if (p > 65535) return false;
  port = p;
  return true;
}

class FileOutput final : public ByteOutput {
 public:
  FileOutput(const std::string& uri, const std::string& path) : f_(path) { stats_.uri = uri; }
  void send(std::string_view m, int sentences) override {
    f_.write(m);
    f_.flush();
    stats_.sentences_written += sentences;
    stats_.bytes_written += static_cast<long long>(m.size());
  }
  void close() override { f_.close(); }

 private:
  OutputFile f_;
};

class StdoutOutput final : public ByteOutput {
 public:
  explicit StdoutOutput(const std::string& uri) { stats_.uri = uri; }
  void send(std::string_view m, int sentences) override {
    write_stdout_checked(m);
    stats_.sentences_written += sentences;
    stats_.bytes_written += static_cast<long long>(m.size());
  }
  void close() override { flush_stdout_checked(); }
};

class UdpOutput final : public ByteOutput {
 public:
  UdpOutput(const std::string& uri, const ByteOutputUri& u, const std::string& key) {
    stats_.uri = uri;
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(u.port);
    const int rc = getaddrinfo(u.host.c_str(), port.c_str(), &hints, &res);
    if (rc != 0) throw Error(key + ": " + uri + ": cannot resolve '" + u.host + "' (" + gai_strerror(rc) + ")");
    int err = 0;
    for (addrinfo* a = res; a && fd_ < 0; a = a->ai_next) {
      fd_ = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
      if (fd_ < 0) {
        err = errno;
        continue;
      }
      if (::connect(fd_, a->ai_addr, a->ai_addrlen) != 0) {
        err = errno;
        ::close(fd_);
        fd_ = -1;
      }
    }
    freeaddrinfo(res);
    if (fd_ < 0) throw Error(key + ": " + uri + ": cannot open a UDP socket (" + std::strerror(err ? err : EINVAL) + ")");
  }
  ~UdpOutput() override { close(); }
  // One datagram per sentence (what NMEA-over-UDP readers expect); one that the socket refuses (its
  // buffer full, nobody listening) is dropped and counted.
  void send(std::string_view m, int) override {
    size_t start = 0;
    while (start < m.size()) {
      size_t end = m.find('\n', start);
      end = end == std::string_view::npos ? m.size() : end + 1;
      const ssize_t r = ::send(fd_, m.data() + start, end - start, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (r == static_cast<ssize_t>(end - start)) {
        ++stats_.sentences_written;
        stats_.bytes_written += r;
      } else {
        ++stats_.sentences_dropped;
      }
      start = end;
    }
  }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

}  // namespace

ByteOutputUri parse_byte_output_uri(const std::string& uri, const std::string& origin, const std::string& key) {
  ByteOutputUri u;
  auto bad = [&](const std::string& why) -> ConfigError {
    return ConfigError(origin, key, "'" + uri + "' " + why + " (outputs: file:PATH, tcp:PORT, tcp:HOST:PORT, udp:HOST:PORT, -)");
  };
  if (uri == "-") return u;
  const auto colon = uri.find(':');
  if (colon == std::string::npos) throw bad("is not an output URI");
  const std::string scheme = uri.substr(0, colon), rest = uri.substr(colon + 1);
  if (scheme == "file") {
    if (rest.empty()) throw bad("names no file");
    u.kind = ByteOutputUri::Kind::File;
    u.path = rest;
    return u;
  }
  if (scheme != "tcp" && scheme != "udp") throw bad("has an unknown scheme '" + scheme + "'");
  const auto last = rest.rfind(':');
  const std::string host = last == std::string::npos ? std::string() : rest.substr(0, last);
  const std::string port = last == std::string::npos ? rest : rest.substr(last + 1);
  if (!parse_port(port, u.port)) throw bad("has no port 0..65535");
  u.host = host;
  if (scheme == "tcp") {
    u.kind = ByteOutputUri::Kind::Tcp;
    if (last != std::string::npos && host.empty()) throw bad("has an empty host");
    return u;
  }
  u.kind = ByteOutputUri::Kind::Udp;
  if (host.empty()) throw bad("needs a host (udp:HOST:PORT)");
  if (u.port == 0) throw bad("needs a port 1..65535");
  return u;
}

std::unique_ptr<ByteOutput> open_byte_output(const std::string& uri, const ByteOutputOptions& opt, const std::string& key) {
  const ByteOutputUri u = parse_byte_output_uri(uri, "<output>", key);
  switch (u.kind) {
    case ByteOutputUri::Kind::File:
      try {
        return std::make_unique<FileOutput>(uri, u.path);
      } catch (const Error& e) {
        throw Error(key + ": " + uri + ": " + e.what());
      }
    case ByteOutputUri::Kind::Stdout: return std::make_unique<StdoutOutput>(uri);
    case ByteOutputUri::Kind::Udp: return std::make_unique<UdpOutput>(uri, u, key);
    case ByteOutputUri::Kind::Tcp: return make_tcp_server_output(uri, u, opt, key);
  }
  throw Error(key + ": " + uri + ": unknown output");
}

}  // namespace gilnav
