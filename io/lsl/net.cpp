#include "io/lsl/net.h"

#include <arpa/inet.h>
#include <netinet/tcp.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "io/lsl/protocol.h"

namespace metrack::lsl {
namespace {

std::string sys_error() { return std::strerror(errno); }

void non_blocking(int fd) { (void)fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

bool try_bind(int fd, const std::string& address, std::uint16_t port) {
  const sockaddr_in a = ipv4(address, port);
  return bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
}

void bind_in_range(int fd, const std::string& address, const char* what) {
  for (int p = kBasePort; p < kBasePort + kPortRange; ++p)
    if (try_bind(fd, address, static_cast<std::uint16_t>(p))) return;
  if (!try_bind(fd, address, 0))
    throw Error("LSL: cannot bind the " + std::string(what) + " socket to " + address + ": " + sys_error());
}

}  // namespace

Scope parse_scope(const std::string& text, const std::string& what) {
  if (text == "machine") return Scope::kMachine;
  if (text == "link") return Scope::kLink;
  if (text == "site") return Scope::kSite;
  throw Error(what + " is '" + text + "'; use machine, link or site");
}

const char* scope_name(Scope scope) {
  switch (scope) {
    case Scope::kMachine: return "machine";
    case Scope::kLink: return "link";
    case Scope::kSite: return "site";
  }
  return "machine";
}

std::vector<std::string> discovery_addresses(Scope scope) {
  std::vector<std::string> a{"127.0.0.1"};
  if (scope >= Scope::kLink) a.insert(a.end(), {"255.255.255.255", "224.0.0.1", "224.0.0.183"});
  if (scope >= Scope::kSite) a.emplace_back("239.255.172.215");
  return a;
}

int multicast_ttl(Scope scope) {
  switch (scope) {
    case Scope::kMachine: return 0;
    case Scope::kLink: return 1;
    case Scope::kSite: return 24;
  }
  return 0;
}

Fd::~Fd() {
  if (fd_ >= 0) ::close(fd_);
}

Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.release();
  }
  return *this;
}

sockaddr_in ipv4(const std::string& address, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (address.empty() || address == "0.0.0.0")
    a.sin_addr.s_addr = htonl(INADDR_ANY);
  else if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1)
    throw Error("LSL: '" + address + "' is not an IPv4 address");
  return a;
}

std::string address_text(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = {0};
  inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return text;
}

Fd udp_socket(const std::string& address, std::uint16_t port) {
  Fd fd(socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd) throw Error("LSL: cannot open a UDP socket: " + sys_error());
  non_blocking(fd.get());
  if (port != 0) {
    const int one = 1;
    setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (!try_bind(fd.get(), address, port))
      throw Error("LSL: cannot bind UDP port " + std::to_string(port) + " on " +
                  (address.empty() ? "every interface" : address) + ": " + sys_error());
  } else {
    bind_in_range(fd.get(), address, "UDP");
  }
  return fd;
}

Fd tcp_listener(const std::string& address) {
  Fd fd(socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd) throw Error("LSL: cannot open a TCP socket: " + sys_error());
  bind_in_range(fd.get(), address, "TCP data");
  if (listen(fd.get(), 16) != 0) throw Error("LSL: cannot listen on " + address + ": " + sys_error());
  non_blocking(fd.get());
  return fd;
}

std::uint16_t local_port(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

bool join_group(int fd, const std::string& group, const std::string& interface_address) {
  ip_mreq m{};
  if (inet_pton(AF_INET, group.c_str(), &m.imr_multiaddr) != 1) return false;
  m.imr_interface = ipv4(interface_address, 0).sin_addr;
  return setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) == 0;
}

Fd tcp_connect(const std::string& address, std::uint16_t port, double timeout_s) {
  const std::string peer = address + ":" + std::to_string(port);
  Fd fd(socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd) throw Error("LSL: cannot open a TCP socket: " + sys_error());
  non_blocking(fd.get());
  const sockaddr_in a = ipv4(address, port);
  if (connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    if (errno != EINPROGRESS) throw Error("LSL: cannot connect to " + peer + ": " + sys_error());
    pollfd p{fd.get(), POLLOUT, 0};
    if (poll(&p, 1, static_cast<int>(timeout_s * 1000)) != 1)
      throw Error("LSL: no connection to " + peer + " within " + std::to_string(timeout_s) + " s");
    int err = 0;
    socklen_t len = sizeof err;
    getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) throw Error("LSL: cannot connect to " + peer + ": " + std::strerror(err));
  }
  const int one = 1;
  setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

}  // namespace metrack::lsl
