#include "tcp_server_output.hpp"

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>
#include <vector>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

using Clock = std::chrono::steady_clock;

bool would_block(int err) { return err == EAGAIN || err == EWOULDBLOCK || err == EINTR; }

class TcpServerOutput final : public ByteOutput {
 public:
  TcpServerOutput(const std::string& uri, const ByteOutputUri& u, const ByteOutputOptions& opt, const std::string& key)
      : stall_s_(opt.tcp_stall_s), send_buffer_(opt.tcp_send_buffer_bytes), clients_(static_cast<size_t>(opt.tcp_max_clients > 0 ? opt.tcp_max_clients : 1)) {
    stats_.uri = uri;
    addrinfo hints{};
    hints.ai_family = u.host.empty() ? AF_INET6 : AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(u.port);
    int rc = getaddrinfo(u.host.empty() ? nullptr : u.host.c_str(), port.c_str(), &hints, &res);
    if (rc != 0 && u.host.empty()) {  // no IPv6: every IPv4 interface
      hints.ai_family = AF_INET;
      rc = getaddrinfo(nullptr, port.c_str(), &hints, &res);
    }
    if (rc != 0) throw Error(key + ": " + uri + ": cannot resolve the address (" + gai_strerror(rc) + ")");
    int err = 0;
    for (addrinfo* a = res; a && fd_ < 0; a = a->ai_next) {
      fd_ = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
      if (fd_ < 0) {
        err = errno;
        continue;
      }
      const int one = 1, zero = 0;
      ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (a->ai_family == AF_INET6) ::setsockopt(fd_, IPPROTO_IPV6, IPV6_V6ONLY, &zero, sizeof zero);  // IPv4 too
      if (::bind(fd_, a->ai_addr, a->ai_addrlen) != 0 || ::listen(fd_, 8) != 0) {
        err = errno;
        ::close(fd_);
        fd_ = -1;
      }
    }
    freeaddrinfo(res);
    if (fd_ < 0) throw Error(key + ": " + uri + ": cannot listen (" + std::strerror(err ? err : EINVAL) + ")");
    sockaddr_storage ss{};
    socklen_t len = sizeof ss;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&ss), &len) == 0)
      port_ = ss.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&ss)->sin6_port)
                                       : ntohs(reinterpret_cast<sockaddr_in*>(&ss)->sin_port);
  }
  ~TcpServerOutput() override { close(); }

  int port() const override { return port_; }

  void send(std::string_view m, int sentences) override {
    if (fd_ < 0) return;
    accept_new();
    const Clock::time_point now = Clock::now();
    for (Client& c : clients_) {
      if (c.fd < 0) continue;
      if (!drain_input(c)) {
        drop_client(c, stats_.clients_closed_gone);
        continue;
      }
      send_to(c, m, sentences, now);
    }
  }

  void close() override {
    for (Client& c : clients_)
      if (c.fd >= 0) {
        ::close(c.fd);
        c.fd = -1;
      }
    stats_.clients_now = 0;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  struct Client {
    int fd = -1;
    std::array<char, kMaxMessage> pending{};  // the unsent rest of a message sent in part
    size_t pending_off = 0, pending_len = 0;
    bool blocked = false;  // nothing could be sent since `blocked_since`
    Clock::time_point blocked_since{};
  };

  void accept_new() {
    for (;;) {
      const int cfd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (cfd < 0) return;  // EAGAIN: no one waiting (other errors: try again at the next message)
      Client* slot = nullptr;
      for (Client& c : clients_)
        if (c.fd < 0) {
          slot = &c;
          break;
        }
      if (!slot) {
        ::close(cfd);
        ++stats_.clients_refused;
        continue;
      }
      const int one = 1;
      ::setsockopt(cfd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      if (send_buffer_ > 0) ::setsockopt(cfd, SOL_SOCKET, SO_SNDBUF, &send_buffer_, sizeof send_buffer_);
      slot->fd = cfd;
      slot->pending_off = slot->pending_len = 0;
      slot->blocked = false;
      ++stats_.clients_connected;
      ++stats_.clients_now;
    }
  }

  // Reads and discards what the client sent (gpsd sends nothing; a terminal may); false when it went away.
  static bool drain_input(Client& c) {
    char buf[256];
    for (;;) {
      const ssize_t r = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
      if (r > 0) continue;
      if (r == 0) return false;
      return would_block(errno);
    }
  }

  void drop_client(Client& c, int& counter) {
    ::close(c.fd);
    c.fd = -1;
    c.pending_len = c.pending_off = 0;
    ++counter;
    --stats_.clients_now;
  }

  // Sends what the socket takes now; returns the bytes sent, or -1 when the client went away.
  static ssize_t try_send(int fd, const char* p, size_t n) {
    const ssize_t r = ::send(fd, p, n, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (r >= 0) return r;
    return would_block(errno) ? 0 : -1;
  }

  void send_to(Client& c, std::string_view m, int sentences, Clock::time_point now) {
    if (c.pending_len > 0) {  // finish the message sent in part first
      const ssize_t r = try_send(c.fd, c.pending.data() + c.pending_off, c.pending_len);
      if (r < 0) return drop_client(c, stats_.clients_closed_gone);
      stats_.bytes_written += r;
      c.pending_off += static_cast<size_t>(r);
      c.pending_len -= static_cast<size_t>(r);
      if (r > 0) c.blocked = false;
    }
    if (c.pending_len > 0 || m.size() > kMaxMessage) {
      stats_.sentences_dropped += sentences;
      return stalled(c, now);
    }
    const ssize_t r = try_send(c.fd, m.data(), m.size());
    if (r < 0) return drop_client(c, stats_.clients_closed_gone);
    if (r == 0) {
      stats_.sentences_dropped += sentences;
      return stalled(c, now);
    }
    stats_.bytes_written += r;
    stats_.sentences_written += sentences;
    c.blocked = false;
    const size_t rest = m.size() - static_cast<size_t>(r);
    if (rest > 0) {
      std::memcpy(c.pending.data(), m.data() + r, rest);
      c.pending_off = 0;
      c.pending_len = rest;
    }
  }

  void stalled(Client& c, Clock::time_point now) {
    if (!c.blocked) {
      c.blocked = true;
      c.blocked_since = now;
      return;
    }
    if (std::chrono::duration<double>(now - c.blocked_since).count() > stall_s_) drop_client(c, stats_.clients_closed_stalled);
  }

  int fd_ = -1;
  int port_ = 0;
  double stall_s_;
  int send_buffer_;
  std::vector<Client> clients_;
};

}  // namespace

std::unique_ptr<ByteOutput> make_tcp_server_output(const std::string& uri, const ByteOutputUri& u, const ByteOutputOptions& opt,
                                                   const std::string& key) {
  return std::make_unique<TcpServerOutput>(uri, u, opt, key);
}

}  // namespace gilnav
