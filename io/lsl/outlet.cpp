#include "io/lsl/outlet.h"

#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include <readerwriterqueue/readerwriterqueue.h>

#include "core/error.h"
#include "io/lsl/clock.h"
#include "io/lsl/protocol.h"
#include "io/lsl/sample_codec.h"
#include "io/thread_name.h"

namespace metrack::lsl {
namespace {

constexpr std::size_t kWireChunkBytes = 64 * 1024;  // what one send() is offered at most
constexpr int kPollTimeoutMs = 2;                    // how often the hand-over queues drain
constexpr int kWokenPollTimeoutMs = 50;              // the same when pushes wake the thread
constexpr double kCloseFlushSeconds = 1.0;           // Server::~Server waits at most this

struct Block {
  double time_s = 0.0;
  std::vector<float> values;
  std::vector<std::string> strings;
};

// One TCP connection to a data port: a request, then maybe a stream of samples.
struct Session {
  enum class Phase { kCommand, kQuery, kStreaming, kFinishing };
  Fd fd;
  std::string peer;
  std::string in;
  Phase phase = Phase::kCommand;
  std::string wire;             // bytes being sent, in order
  std::size_t wire_sent = 0;
  std::deque<std::string> backlog;  // encoded samples not yet in `wire`
  std::size_t max_backlog = 0;
  bool dead = false;
};

// Wakes the network thread's poll (eventfd; a full counter or an error only means it
// is awake already).
void wake(int fd) {
  if (fd < 0) return;
  const std::uint64_t one = 1;
  (void)!write(fd, &one, sizeof one);
}

std::string host_name() {
  char name[256] = {0};
  if (gethostname(name, sizeof name - 1) != 0) return "localhost";
  return name;
}

}  // namespace

struct Outlet::State {
  StreamInfo info;
  std::string shortinfo_xml, fullinfo_xml;
  std::vector<Block> pool;
  moodycamel::ReaderWriterQueue<Block*> filled;   // producer -> network thread
  moodycamel::ReaderWriterQueue<Block*> empties;  // network thread -> producer
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<int> consumers{0};
  Fd service, listener;
  std::vector<std::unique_ptr<Session>> sessions;
  std::size_t max_buffered_samples = 1;
  int wake_fd = -1;  // the server's eventfd when pushes wake its thread (ServerOptions::wake_on_push)

  explicit State(std::size_t capacity) : pool(capacity), filled(capacity), empties(capacity) {}
};

bool Outlet::push(const float* values, double time_s) {
  Block* b = nullptr;
  if (state_->info.format != ChannelFormat::kFloat32 || !state_->empties.try_dequeue(b)) {
    state_->dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  b->time_s = time_s;
  std::copy(values, values + state_->info.channel_count, b->values.begin());
  state_->filled.try_enqueue(b);  // cannot fail: the queue holds the whole pool
  wake(state_->wake_fd);
  return true;
}

bool Outlet::push(const std::vector<std::string>& values, double time_s) {
  Block* b = nullptr;
  if (state_->info.format != ChannelFormat::kString ||
      values.size() != static_cast<std::size_t>(state_->info.channel_count) ||
      !state_->empties.try_dequeue(b)) {
    state_->dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  b->time_s = time_s;
  b->strings = values;
  state_->filled.try_enqueue(b);
  wake(state_->wake_fd);
  return true;
}

const StreamInfo& Outlet::info() const { return state_->info; }
std::uint64_t Outlet::dropped() const { return state_->dropped.load(std::memory_order_relaxed); }
int Outlet::consumers() const { return state_->consumers.load(std::memory_order_relaxed); }

struct Server::Impl {
  std::vector<std::unique_ptr<Outlet::State>> states;
  std::vector<Outlet> outlets;
  Fd responder;
  Fd wake;  // eventfd, with ServerOptions::wake_on_push
  std::atomic<bool> stop{false};
  std::mutex notes_mutex;
  std::vector<std::string> notes;
  std::thread thread;

  void note(std::string text) {
    std::lock_guard<std::mutex> lock(notes_mutex);
    if (notes.size() < 1000) notes.push_back(std::move(text));
  }
  void run();
  void answer_datagrams(int fd, Outlet::State* own);
  void accept_sessions(Outlet::State& s);
  void read_session(Outlet::State& s, Session& c);
  void handle_input(Outlet::State& s, Session& c);
  void start_feed(Outlet::State& s, Session& c, std::size_t head_bytes);
  void drain(Outlet::State& s);
  static void flush(Session& c);
};

Server::Server(std::vector<StreamInfo> infos, const NetworkOptions& network, const ServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const std::string bind_address =
      !network.listen_address.empty() ? network.listen_address
                                      : (network.scope == Scope::kMachine ? "127.0.0.1" : "0.0.0.0");
  const std::string host = host_name();
  const double created = local_clock_s();
  for (StreamInfo& info : infos) {
    if (info.name.empty()) throw Error("LSL outlet: a stream needs a name");
    if (info.channel_count < 1 || info.channel_count > kMaxChannels)
      throw Error("LSL outlet '" + info.name + "': channel count " + std::to_string(info.channel_count) +
                  " outside [1, " + std::to_string(kMaxChannels) + "]");
    if (!(info.nominal_srate_hz >= 0.0 && info.nominal_srate_hz <= kMaxRateHz))
      throw Error("LSL outlet '" + info.name + "': nominal rate outside [0, 100000] Hz");
    const double rate = info.nominal_srate_hz > 0 ? info.nominal_srate_hz : 100.0;
    const auto capacity = static_cast<std::size_t>(std::max(256.0, std::ceil(rate * options.handover_s)));
    auto state = std::make_unique<Outlet::State>(capacity);
    state->max_buffered_samples =
        static_cast<std::size_t>(std::max(1.0, std::ceil(rate * options.max_buffered_s)));
    for (Block& b : state->pool) {
      b.values.assign(info.format == ChannelFormat::kFloat32 ? static_cast<std::size_t>(info.channel_count) : 0, 0.0f);
      state->empties.try_enqueue(&b);
    }
    state->service = udp_socket(bind_address, 0);
    state->listener = tcp_listener(bind_address);
    info.version = kProtocolVersion;
    info.uid = random_uid();
    info.created_at_s = created;
    info.session_id = "default";
    info.hostname = host;
    info.v4data_port = local_port(state->listener.get());
    info.v4service_port = local_port(state->service.get());
    info.v6data_port = info.v6service_port = 0;  // IPv4 only (decision 0036)
    state->shortinfo_xml = to_xml(info, false);
    state->fullinfo_xml = to_xml(info, true);
    state->info = std::move(info);
    impl_->states.push_back(std::move(state));
  }
  for (auto& s : impl_->states) impl_->outlets.emplace_back(s.get());
  // One discovery socket for all of this process's outlets (a datagram sent to
  // 127.0.0.1 reaches one of several sockets sharing the port, not each).
  // Multicast and broadcast reach only a socket bound to every interface; the groups
  // are joined on the listen address's interface.
  const std::string responder_address = network.scope == Scope::kMachine ? bind_address : "0.0.0.0";
  impl_->responder = udp_socket(responder_address, kMulticastPort);
  if (network.scope != Scope::kMachine) {
    for (const std::string& group : discovery_addresses(network.scope)) {
      if (group == "127.0.0.1" || group == "255.255.255.255" || group == "224.0.0.1") continue;
      if (!join_group(impl_->responder.get(), group, network.listen_address))
        impl_->note("LSL: could not join multicast group " + group + ": " + std::strerror(errno));
    }
  }
  if (options.wake_on_push) {
    impl_->wake = Fd(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!impl_->wake) throw Error(std::string("LSL outlet: cannot create an eventfd: ") + std::strerror(errno));
    for (auto& s : impl_->states) s->wake_fd = impl_->wake.get();
  }
  impl_->thread = std::thread([impl = impl_.get()] { impl->run(); });
}

Server::~Server() {
  impl_->stop.store(true);
  wake(impl_->wake.get());
  if (impl_->thread.joinable()) impl_->thread.join();
}

Outlet& Server::outlet(std::size_t k) { return impl_->outlets.at(k); }
std::size_t Server::size() const { return impl_->outlets.size(); }

std::vector<std::string> Server::take_notes() {
  std::lock_guard<std::mutex> lock(impl_->notes_mutex);
  return std::exchange(impl_->notes, {});
}

void Server::Impl::run() {
  io::name_this_thread("lsl-outlet");
  std::vector<pollfd> fds;
  std::vector<std::size_t> polled;  // sessions polled per outlet (accept adds more)
  double closing_since = -1.0;
  for (;;) {
    // On stop, what the producer pushed is still handed to the consumers, for up to
    // kCloseFlushSeconds; then every connection closes.
    if (stop.load(std::memory_order_relaxed)) {
      const double now = local_clock_s();
      if (closing_since < 0) closing_since = now;
      bool pending = false;
      for (auto& s : states) {
        pending = pending || s->filled.peek() != nullptr;
        for (auto& c : s->sessions) pending = pending || c->wire_sent < c->wire.size() || !c->backlog.empty();
      }
      if (!pending || now - closing_since > kCloseFlushSeconds) break;
    }
    fds.clear();
    polled.clear();
    fds.push_back({responder.get(), POLLIN, 0});
    for (auto& s : states) {
      polled.push_back(s->sessions.size());
      fds.push_back({s->service.get(), POLLIN, 0});
      fds.push_back({s->listener.get(), POLLIN, 0});
      for (auto& c : s->sessions)
        fds.push_back({c->fd.get(), static_cast<short>(POLLIN | (c->wire.size() > c->wire_sent ? POLLOUT : 0)), 0});
    }
    if (wake) fds.push_back({wake.get(), POLLIN, 0});  // last: the indices below stay
    (void)poll(fds.data(), fds.size(), wake ? kWokenPollTimeoutMs : kPollTimeoutMs);
    if (wake && (fds.back().revents & POLLIN)) {
      std::uint64_t count = 0;
      (void)!read(wake.get(), &count, sizeof count);  // reset; the queues are drained below
    }
    std::size_t k = 0;
    if (fds[k++].revents & POLLIN) answer_datagrams(responder.get(), nullptr);
    for (std::size_t o = 0; o < states.size(); ++o) {
      Outlet::State& s = *states[o];
      if (fds[k++].revents & POLLIN) answer_datagrams(s.service.get(), &s);
      if (fds[k++].revents & POLLIN) accept_sessions(s);
      for (std::size_t j = 0; j < polled[o]; ++j, ++k)
        if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) read_session(s, *s.sessions[j]);
    }
    int consumers = 0;
    for (auto& s : states) {
      drain(*s);
      for (auto& c : s->sessions) flush(*c);
      std::erase_if(s->sessions, [](const std::unique_ptr<Session>& c) { return c->dead; });
      consumers = 0;
      for (auto& c : s->sessions) consumers += c->phase == Session::Phase::kStreaming;
      s->consumers.store(consumers, std::memory_order_relaxed);
    }
  }
}

// Shortinfo queries (every socket) and time-sync probes (a stream's own service
// socket only, as liblsl). `own` is null for the shared discovery socket.
void Server::Impl::answer_datagrams(int fd, Outlet::State* own) {
  char buffer[65536];
  for (int budget = 64; budget > 0; --budget) {
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = recvfrom(fd, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) return;
    const double t1 = local_clock_s();
    UdpRequest request;
    try {
      request = parse_udp_request(std::string_view(buffer, static_cast<std::size_t>(n)));
    } catch (const Error& e) {
      note(std::string(e.what()) + " (from " + address_text(from) + ")");
      continue;
    }
    if (request.shortinfo) {
      sockaddr_in to = from;
      to.sin_port = htons(request.shortinfo->return_port);
      for (auto& s : states) {
        if (own && s.get() != own) continue;
        if (!matches_query(s->info, request.shortinfo->query)) continue;
        const std::string reply = format_shortinfo_reply(request.shortinfo->query_id, s->shortinfo_xml);
        (void)sendto(fd, reply.data(), reply.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to);
      }
    } else if (request.timedata && own) {
      const std::string reply = format_timedata_reply({request.timedata->wave_id, request.timedata->t0_s, t1, local_clock_s()});
      (void)sendto(fd, reply.data(), reply.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&from), sizeof from);
    }
  }
}

void Server::Impl::accept_sessions(Outlet::State& s) {
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const int fd = accept4(s.listener.get(), reinterpret_cast<sockaddr*>(&from), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // as liblsl
    auto c = std::make_unique<Session>();
    c->fd = Fd(fd);
    c->peer = address_text(from) + ":" + std::to_string(ntohs(from.sin_port));
    if (s.sessions.size() >= 64) {
      note("LSL outlet '" + s.info.name + "': more than 64 connections; refused " + c->peer);
      continue;
    }
    s.sessions.push_back(std::move(c));
  }
}

void Server::Impl::read_session(Outlet::State& s, Session& c) {
  char buffer[4096];
  for (;;) {
    const ssize_t n = recv(c.fd.get(), buffer, sizeof buffer, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
      c.dead = true;  // the consumer closed the connection
      return;
    }
    if (n < 0) break;
    if (c.phase == Session::Phase::kCommand || c.phase == Session::Phase::kQuery) c.in.append(buffer, static_cast<std::size_t>(n));
    if (c.in.size() > kMaxHeaderBytes) {
      note("LSL outlet '" + s.info.name + "': request of more than " + std::to_string(kMaxHeaderBytes) +
           " bytes from " + c.peer + "; connection closed");
      c.dead = true;
      return;
    }
  }
  try {
    handle_input(s, c);
  } catch (const Error& e) {
    note(std::string(e.what()) + " (outlet '" + s.info.name + "', from " + c.peer + "); connection closed");
    c.dead = true;
  }
}

void Server::Impl::handle_input(Outlet::State& s, Session& c) {
  if (c.phase == Session::Phase::kCommand) {
    const std::size_t nl = c.in.find('\n');
    if (nl == std::string::npos) return;
    switch (tcp_method(std::string_view(c.in).substr(0, nl))) {
      case TcpMethod::kShortinfo:
        c.in.erase(0, nl + 1);
        c.phase = Session::Phase::kQuery;
        break;
      case TcpMethod::kFullinfo:
        c.wire += s.fullinfo_xml;
        c.phase = Session::Phase::kFinishing;
        return;
      case TcpMethod::kStreamfeed:
        if (const auto end = head_end(c.in)) start_feed(s, c, *end);
        return;
      case TcpMethod::kUnknown:
        throw Error("LSL: unknown request '" + c.in.substr(0, std::min<std::size_t>(nl, 40)) + "'");
    }
  }
  if (c.phase == Session::Phase::kQuery) {
    const std::size_t nl = c.in.find('\n');
    if (nl == std::string::npos) return;
    std::string query = c.in.substr(0, nl);
    while (!query.empty() && (query.back() == '\r' || query.back() == ' ')) query.pop_back();
    if (matches_query(s.info, query)) c.wire += s.shortinfo_xml;
    c.phase = Session::Phase::kFinishing;
  }
}

void Server::Impl::start_feed(Outlet::State& s, Session& c, std::size_t head_bytes) {
  const FeedRequest r = parse_feed_request(std::string_view(c.in).substr(0, head_bytes));
  c.in.clear();
  c.phase = Session::Phase::kFinishing;
  FeedResponse response;
  if (r.protocol_version < 110)
    throw Error("LSL: a protocol-1.00 streamfeed request (metrack serves 1.10 only)");
  if (r.protocol_version / 100 > kProtocolVersion / 100) {
    response.status = 505;
  } else if (!r.uid.empty() && r.uid != s.info.uid) {
    response.status = 404;
  } else if (!r.has_ieee754_floats ||
             (s.info.format == ChannelFormat::kFloat32 && r.value_size >= 0 && r.value_size != 4)) {
    throw Error("LSL: the consumer has no IEEE-754 float32 of 4 bytes (liblsl would fall back to protocol 1.00)");
  }
  if (response.status != 200) {
    c.wire += format_feed_response(response);
    return;
  }
  response.uid = s.info.uid;
  response.suppress_subnormals = s.info.format == ChannelFormat::kFloat32 && !r.supports_subnormals;
  c.wire += format_feed_response(response);
  c.wire += test_pattern_samples(s.info);
  if (r.max_buffer_length > 0) {
    c.phase = Session::Phase::kStreaming;
    c.max_backlog = std::min(static_cast<std::size_t>(r.max_buffer_length), s.max_buffered_samples);
  }
}

// Moves the producer's samples to every streaming consumer's backlog (oldest dropped
// past its bound) and returns the blocks to the producer.
void Server::Impl::drain(Outlet::State& s) {
  Block* b = nullptr;
  std::string encoded;
  const bool any = std::any_of(s.sessions.begin(), s.sessions.end(), [](const std::unique_ptr<Session>& c) {
    return c->phase == Session::Phase::kStreaming && !c->dead;
  });
  while (s.filled.try_dequeue(b)) {
    if (!any) {  // nobody to send to: the block goes straight back
      s.empties.try_enqueue(b);
      continue;
    }
    encoded.clear();
    if (s.info.format == ChannelFormat::kFloat32)
      append_float_sample(encoded, b->time_s, b->values.data(), s.info.channel_count);
    else
      append_string_sample(encoded, b->time_s, b->strings);
    s.empties.try_enqueue(b);
    for (auto& c : s.sessions) {
      if (c->phase != Session::Phase::kStreaming || c->dead) continue;
      c->backlog.push_back(encoded);
      while (c->backlog.size() > c->max_backlog) c->backlog.pop_front();
    }
  }
}

void Server::Impl::flush(Session& c) {
  while (!c.dead) {
    if (c.wire_sent == c.wire.size()) {
      c.wire.clear();
      c.wire_sent = 0;
      while (!c.backlog.empty() && c.wire.size() < kWireChunkBytes) {
        c.wire += c.backlog.front();
        c.backlog.pop_front();
      }
      if (c.wire.empty()) {
        if (c.phase == Session::Phase::kFinishing) c.dead = true;  // all sent: close
        return;
      }
    }
    const ssize_t n = send(c.fd.get(), c.wire.data() + c.wire_sent, c.wire.size() - c.wire_sent,
                           MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK) c.dead = true;
      return;
    }
    c.wire_sent += static_cast<std::size_t>(n);
  }
}

}  // namespace metrack::lsl
