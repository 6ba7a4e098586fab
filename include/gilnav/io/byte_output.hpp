// Byte-stream outputs named by a URI (the NMEA outputs of a run, `--nmea URI`):
//   file:PATH        a file (or a device such as a serial port), relative to the working directory;
//                    flushed after every message; a write failure is an Error naming the path
//   -                standard output, flushed after every message
//   tcp:PORT         a TCP server on every interface (tcp:HOST:PORT: on HOST's address only; PORT 0:
//                    one the system picks, see port()) that clients such as gpsd connect to
//   udp:HOST:PORT    UDP datagrams (one per sentence) to HOST:PORT
// The TCP server never blocks and never raises SIGPIPE: its listening socket is non-blocking and polled
// at every message (new clients accepted up to a fixed maximum, more refused and counted); messages
// are sent with MSG_DONTWAIT | MSG_NOSIGNAL. A client that cannot take a message (its socket buffer
// full) gets that message dropped and counted (the rest of a message sent in part is kept, in a fixed
// buffer per client, so that the stream stays whole sentences); a client that has taken nothing for
// longer than the stall limit is closed and counted; a client that went away (end of stream, reset)
// is closed and counted. Nothing is allocated per message once the output is open.
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace gilnav {

struct ByteOutputOptions {
  int tcp_max_clients = 4;   // clients served at once by a tcp: output; more are refused (counted)
  double tcp_stall_s = 5.0;  // a client that takes nothing this long [s] is closed (counted)
  // The kernel's send buffer per tcp client [bytes] (SO_SNDBUF; 0: the system's, which grows to
  // megabytes): bounds the memory a slow client holds and how much it is behind before it is dropped.
  int tcp_send_buffer_bytes = 65536;
};

struct ByteOutputStats {
  std::string uri;
  // Sentences: written (tcp: summed over the clients), dropped (a client or the UDP socket could not
  // take them). A tcp output without clients writes nothing and drops nothing.
  long long sentences_written = 0;
  long long sentences_dropped = 0;
  long long bytes_written = 0;
  // tcp only.
  int clients_connected = 0;       // accepted over the run
  int clients_refused = 0;         // beyond tcp_max_clients
  int clients_closed_stalled = 0;  // closed after tcp_stall_s without progress
  int clients_closed_gone = 0;     // went away (end of stream, reset, an error)
  int clients_now = 0;             // connected at the moment
};

struct ByteOutputUri {
  enum class Kind { File, Stdout, Tcp, Udp } kind = Kind::Stdout;
  std::string path;  // File
  std::string host;  // Udp; Tcp: the bind address (empty: every interface)
  int port = 0;
};

// Throws ConfigError(origin, key, ...) naming the URI and the accepted forms.
ByteOutputUri parse_byte_output_uri(const std::string& uri, const std::string& origin, const std::string& key);

class ByteOutput {
 public:
  virtual ~ByteOutput() = default;
  // One message of `sentences` NMEA sentences (whole lines, at most kMaxMessage bytes; longer ones are
  // dropped and counted). Throws Error only for a file or standard output that cannot be written.
  virtual void send(std::string_view message, int sentences) = 0;
  // Completes the output (a file: flushed and closed, throwing Error on a write failure; sockets closed).
  virtual void close() = 0;
  // The bound port of a tcp: output (the system's choice for tcp:0); 0 for the others.
  virtual int port() const { return 0; }
  const ByteOutputStats& stats() const { return stats_; }

  static constexpr size_t kMaxMessage = 2048;

 protected:
  ByteOutputStats stats_;
};

// Opens the output (a tcp: output listens from here on). Throws Error naming key and URI when it cannot
// (a file that cannot be created, a port in use, a host that does not resolve).
std::unique_ptr<ByteOutput> open_byte_output(const std::string& uri, const ByteOutputOptions& opt, const std::string& key);

}  // namespace gilnav
