// The tcp: form of ByteOutput (io/byte_output.hpp): a non-blocking TCP server polled at every message.
#pragma once

#include <memory>
#include <string>

#include "gilnav/io/byte_output.hpp"

namespace gilnav {

// Listens on u.host (every interface when empty) : u.port. Throws Error naming key and URI when it cannot.
std::unique_ptr<ByteOutput> make_tcp_server_output(const std::string& uri, const ByteOutputUri& u, const ByteOutputOptions& opt,
                                                   const std::string& key);

}  // namespace gilnav
