#pragma once
// The sockets of metrack's LSL code (POSIX, IPv4, non-blocking): an owned descriptor,
// and where discovery may reach (docs/user/lsl.md#network).
#include <netinet/in.h>

#include <cstdint>
#include <string>
#include <vector>

namespace metrack::lsl {

// How far discovery reaches, as liblsl's multicast.ResolveScope:
//   machine  127.0.0.1 only (the default: nothing leaves this computer)
//   link     also 255.255.255.255, 224.0.0.1 and 224.0.0.183 (TTL 1: the local network)
//   site     also 239.255.172.215 (TTL 24)
enum class Scope { kMachine, kLink, kSite };

struct NetworkOptions {
  Scope scope = Scope::kMachine;
  // The IPv4 address whose interface serves the streams (data, service and discovery
  // sockets bind it); empty: 127.0.0.1 for machine scope, every interface otherwise.
  std::string listen_address;
};

// "machine", "link", "site" -> Scope; throws metrack::Error naming `what` otherwise.
Scope parse_scope(const std::string& text, const std::string& what);
const char* scope_name(Scope scope);

// The discovery addresses of a scope (liblsl's defaults), and its multicast TTL.
std::vector<std::string> discovery_addresses(Scope scope);
int multicast_ttl(Scope scope);

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd();
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int f = fd_;
    fd_ = -1;
    return f;
  }
  explicit operator bool() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

sockaddr_in ipv4(const std::string& address, std::uint16_t port);  // throws on a bad address
std::string address_text(const sockaddr_in& a);

// A non-blocking UDP socket bound to `address`: on `port` when not 0 (with
// SO_REUSEADDR, as liblsl's multicast responders), else on the first free port of
// liblsl's range 16572..16603, else any. Throws metrack::Error saying why.
Fd udp_socket(const std::string& address, std::uint16_t port);
// A non-blocking listening TCP socket on `address`, port as above (range, then any).
Fd tcp_listener(const std::string& address);
std::uint16_t local_port(int fd);

// Joins an IPv4 multicast group on the interface of `interface_address` (empty: the
// default). Returns false when the system refuses.
bool join_group(int fd, const std::string& group, const std::string& interface_address);

// A blocking-with-timeout TCP connection; throws metrack::Error naming the peer.
Fd tcp_connect(const std::string& address, std::uint16_t port, double timeout_s);

}  // namespace metrack::lsl
