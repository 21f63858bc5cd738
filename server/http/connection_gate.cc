// The connection front (see the header): level-triggered epoll over the listening socket, a wake-up eventfd and
// every connection the front holds; deadlines in one set ordered by time; idle connections in lists oldest first
// (all, and per address) so the one to close when a limit is reached is found at once.
#include "server/http/connection_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>

#include "server/http/raw_response.h"

namespace fieldtune {
namespace {

constexpr int kMaxEvents = 256;
constexpr int kMaxWaitMs = 1000;       // the loop wakes at least this often (Stop() also wakes it)
constexpr int kMaxAcceptsPerWake = 256;  // then the connections already open get their turn
constexpr std::size_t kReadChunk = 16384;
constexpr char kHeadEnd[] = "\r\n\r\n";

std::string AddressOf(const sockaddr_storage& addr) {
  char text[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    ::inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in&>(addr).sin_addr, text, sizeof text);
  } else if (addr.ss_family == AF_INET6) {
    ::inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6&>(addr).sin6_addr, text, sizeof text);
  }
  return text;
}

int PortOf(const sockaddr_storage& addr) {
  if (addr.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in&>(addr).sin_port);
  if (addr.ss_family == AF_INET6) return ntohs(reinterpret_cast<const sockaddr_in6&>(addr).sin6_port);
  return 0;
}

// Calls fn(name, value) for each header field of a request head (its request line skipped) until fn returns false.
template <typename Fn>
void ForEachHeader(const std::string& head, Fn fn) {
  std::size_t pos = head.find("\r\n");
  while (pos != std::string::npos && pos + 2 < head.size()) {
    std::size_t start = pos + 2, end = head.find("\r\n", start);
    if (end == std::string::npos || end == start) break;
    std::size_t colon = head.find(':', start);
    pos = end;
    if (colon == std::string::npos || colon > end) continue;
    std::size_t v = head.find_first_not_of(" \t", colon + 1);
    if (!fn(head.substr(start, colon - start), v < end ? head.substr(v, end - v) : std::string())) return;
  }
}

// The Content-Length of a body worth receiving here before a worker takes the request: none when the body is
// chunked, when the client waits for 100 Continue, or when it is over `max_bytes` (the worker reads those).
std::size_t BufferedBodyLength(const std::string& head, std::size_t max_bytes) {
  std::size_t length = 0;
  ForEachHeader(head, [&](const std::string& name, const std::string& value) {
    if (EqualsIgnoringCase(name, "transfer-encoding") || EqualsIgnoringCase(name, "expect")) {
      length = 0;
      return false;
    }
    if (EqualsIgnoringCase(name, "content-length")) {
      std::size_t n = 0, i = 0;
      for (; i < value.size() && value[i] >= '0' && value[i] <= '9' && n <= max_bytes; ++i) {
        n = n * 10 + static_cast<std::size_t>(value[i] - '0');
      }
      if (i == 0 || n > max_bytes) {  // malformed or large: httplib decides
        length = 0;
        return false;
      }
      length = n;
    }
    return true;
  });
  return length;
}

// A request with neither Content-Length nor Transfer-Encoding has a body of length zero (RFC 9112 section 6.3).
// httplib 0.11 would read such a POST/PUT/PATCH/DELETE body until the connection closes (a 408 after the read
// timeout), so the head gets an explicit "Content-Length: 0" (GET and HEAD, which httplib never reads a body for,
// stay as they came). Returns the bytes inserted.
std::size_t FrameBodylessRequest(std::string* received, std::size_t head_end) {
  const std::string head = received->substr(0, head_end);
  if (head.rfind("GET ", 0) == 0 || head.rfind("HEAD ", 0) == 0) return 0;
  bool framed = false;
  ForEachHeader(head + "\r\n", [&](const std::string& name, const std::string&) {
    framed = EqualsIgnoringCase(name, "content-length") || EqualsIgnoringCase(name, "transfer-encoding");
    return !framed;
  });
  if (framed) return 0;
  static constexpr char kZeroLength[] = "Content-Length: 0\r\n";
  received->insert(head_end + 2, kZeroLength);
  return std::strlen(kZeroLength);
}

GateClock::duration Ms(int ms) { return std::chrono::milliseconds(ms); }

// Empty lines before a request line are ignored (RFC 9112 section 2.2).
void SkipEmptyLines(std::string* received) {
  std::size_t skip = received->find_first_not_of("\r\n");
  received->erase(0, skip == std::string::npos ? received->size() : skip);
}

}  // namespace

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

bool RequestArrived(GateConnection* c, const GateOptions& options, GateClock::time_point now) {
  if (!c->head_complete) {
    std::size_t end = c->received.find(kHeadEnd);
    // Over the longest head: the worker reads on (within the header deadline) and httplib refuses it.
    if (end == std::string::npos) return c->received.size() >= options.max_head_bytes;
    end += FrameBodylessRequest(&c->received, end);
    c->head_complete = true;
    c->head_done = now;
    c->head_bytes = end + std::strlen(kHeadEnd);
    std::size_t body = BufferedBodyLength(c->received.substr(0, c->head_bytes), options.max_buffered_body_bytes);
    // Buffered only while it fits what the front reads ahead (else the worker reads it).
    c->body_wanted = c->head_bytes + body <= options.max_head_bytes + options.max_buffered_body_bytes ? body : 0;
  }
  return c->received.size() >= c->head_bytes + c->body_wanted;
}

void StartNextRequest(GateConnection* c, GateClock::time_point now) {
  SkipEmptyLines(&c->received);
  c->head_complete = false;
  c->head_bytes = c->body_wanted = 0;
  c->head_started = now;
}

Problem RequestTimeoutProblem(const GateOptions& o) {
  return {ProblemKind::kRequestTimeout,
          "the request was not received in time (line and headers within " +
              std::to_string(o.header_timeout_ms / 1000) + " s, the body at " + std::to_string(o.min_body_rate) +
              " bytes/s or more after its first " + std::to_string(o.read_timeout_ms / 1000) +
              " s, the whole request within " + std::to_string(o.request_timeout_ms / 1000) +
              " s, no pause over the read timeout)",
          "", nullptr};
}

ConnectionGate::ConnectionGate(int listen_fd, GateOptions options, Metrics* metrics, Dispatch dispatch)
    : listen_fd_(listen_fd), options_(options), metrics_(metrics), dispatch_(std::move(dispatch)) {
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  spare_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

ConnectionGate::~ConnectionGate() {
  for (int fd : {epoll_fd_, wake_fd_, spare_fd_}) {
    if (fd >= 0) ::close(fd);
  }
}

bool ConnectionGate::Run() {
  if (epoll_fd_ < 0 || wake_fd_ < 0) return false;
  int flags = ::fcntl(listen_fd_, F_GETFL);
  if (flags < 0 || ::fcntl(listen_fd_, F_SETFL, flags | O_NONBLOCK) != 0) return false;
  for (int fd : {listen_fd_, wake_fd_}) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = fd;
    if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) return false;
  }
  bool ok = true;
  epoll_event events[kMaxEvents];
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stop_requested_) break;
    }
    int n = ::epoll_wait(epoll_fd_, events, kMaxEvents, WaitMs(GateClock::now()));
    if (n < 0 && errno != EINTR) {
      ok = false;
      break;
    }
    GateClock::time_point now = GateClock::now();
    for (int i = 0; i < n; ++i) {
      int fd = events[i].data.fd;
      if (fd == wake_fd_) {
        std::uint64_t count;
        [[maybe_unused]] ssize_t r = ::read(wake_fd_, &count, sizeof count);
        TakeReturned(now);
      } else if (fd == listen_fd_) {
        if (events[i].events & (EPOLLERR | EPOLLHUP)) {
          ok = false;
          std::lock_guard<std::mutex> lock(mu_);
          stop_requested_ = true;
        } else {
          AcceptAll(now);
        }
      } else if (auto it = connections_.find(fd); it != connections_.end()) {
        OnReadable(it->second.get(), now);
      }
    }
    Expire(GateClock::now());
  }
  Shutdown();
  return ok;
}

void ConnectionGate::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_requested_ = true;
  }
  Wake();
}

void ConnectionGate::Return(GateConnection* c, bool keep_alive) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopped_) {
      bool was_empty = returned_.empty();
      returned_.emplace_back(c, keep_alive);
      if (was_empty) Wake();
      return;
    }
  }
  ::close(c->fd);  // the front has gone: it gave this connection up in Shutdown()
  delete c;
}

void ConnectionGate::Wake() {
  std::uint64_t one = 1;
  [[maybe_unused]] ssize_t r = ::write(wake_fd_, &one, sizeof one);
}

void ConnectionGate::AcceptAll(GateClock::time_point now) {
  for (int i = 0; i < kMaxAcceptsPerWake; ++i) {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    int fd = ::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      if (errno == EMFILE || errno == ENFILE) {
        // Out of descriptors: close the oldest idle connection, or take this one into the spare and refuse it.
        if (GateConnection* oldest = OldestIdle("", now)) {
          ConnectionEvent evicted = ConnectionEvent::kIdleEvicted;
          Close(oldest, &evicted);
          continue;
        }
        if (spare_fd_ >= 0) {
          ::close(spare_fd_);
          int refused = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
          if (refused >= 0) Refuse(refused, ConnectionEvent::kRefusedTotal);
          spare_fd_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
          if (refused >= 0) continue;
        }
      }
      return;  // EAGAIN (all accepted) or a transient error: the next readiness retries
    }
    std::string address = AddressOf(addr);
    ConnectionEvent refusal = ConnectionEvent::kRefusedTotal;
    if (!MakeRoom(address, now, &refusal)) {
      Refuse(fd, refusal);
      continue;
    }
    int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // else each response waits for a delayed ACK
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = fd;
    if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) != 0) {
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<GateConnection>();
    c->fd = fd;
    c->address = std::move(address);
    c->port = PortOf(addr);
    sockaddr_storage local{};
    socklen_t local_len = sizeof local;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &local_len) == 0) {
      c->local_address = AddressOf(local);
      c->local_port = PortOf(local);
    }
    GateConnection* p = c.get();
    connections_[fd] = std::move(c);
    ++addresses_[p->address].open;
    metrics_->RecordConnection(ConnectionEvent::kAccepted);
    metrics_->SetOpenConnections(static_cast<std::int64_t>(connections_.size()));
    SetIdle(p, now);
  }
}

bool ConnectionGate::MakeRoom(const std::string& address, GateClock::time_point now, ConnectionEvent* refusal) {
  ConnectionEvent evicted = ConnectionEvent::kIdleEvicted;
  if (auto it = addresses_.find(address);
      it != addresses_.end() && it->second.open >= options_.max_connections_per_address) {
    GateConnection* oldest = OldestIdle(address, now);
    if (!oldest) {
      *refusal = ConnectionEvent::kRefusedPerAddress;
      return false;
    }
    Close(oldest, &evicted);
  }
  if (static_cast<int>(connections_.size()) >= options_.max_connections) {
    GateConnection* oldest = OldestIdle("", now);
    if (!oldest) {
      *refusal = ConnectionEvent::kRefusedTotal;
      return false;
    }
    Close(oldest, &evicted);
  }
  return true;
}

GateConnection* ConnectionGate::OldestIdle(const std::string& address, GateClock::time_point now) {
  // Looked up afresh each time: reading a connection that then turns out closed can erase its address's entry.
  auto list = [&]() -> std::list<GateConnection*>* {
    if (address.empty()) return &idle_;
    auto it = addresses_.find(address);
    return it == addresses_.end() ? nullptr : &it->second.idle;
  };
  for (std::list<GateConnection*>* idle = list(); idle && !idle->empty(); idle = list()) {
    GateConnection* c = idle->front();
    int waiting = 0;
    if (::ioctl(c->fd, FIONREAD, &waiting) != 0 || waiting == 0) return c;
    OnReadable(c, now);  // its request arrived in the same wake-up as this accept: it is receiving, not idle
    std::list<GateConnection*>* after = list();
    if (after && !after->empty() && after->front() == c) return c;  // still idle after all
  }
  return nullptr;
}

void ConnectionGate::Refuse(int fd, ConnectionEvent refusal) {
  std::string detail = refusal == ConnectionEvent::kRefusedPerAddress
                           ? "too many connections from this address (at most " +
                                 std::to_string(options_.max_connections_per_address) + " open at once, none idle)"
                           : "the server has too many connections open";
  std::string reply = RawProblemResponse({ProblemKind::kUnavailable, detail, "", nullptr}, "Retry-After: 1\r\n");
  char sink[4096];
  while (::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0) {
  }  // what already arrived, so that close() sends a FIN after the reply rather than a reset
  [[maybe_unused]] ssize_t sent = ::send(fd, reply.data(), reply.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  ::close(fd);
  metrics_->RecordConnection(refusal);
}

void ConnectionGate::OnReadable(GateConnection* c, GateClock::time_point now) {
  if (c->state == GateConnection::State::kBusy) return;  // an event from before it was dispatched
  const std::size_t limit = options_.max_head_bytes + options_.max_buffered_body_bytes;
  char buffer[kReadChunk];
  bool closed = false;
  while (c->received.size() < limit) {
    ssize_t n = ::recv(c->fd, buffer, sizeof buffer, 0);
    if (n > 0) {
      c->received.append(buffer, static_cast<std::size_t>(n));
      if (static_cast<std::size_t>(n) < sizeof buffer) break;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    closed = true;  // the peer closed (or reset) the connection
    break;
  }
  if (closed) {
    Close(c, nullptr);
    return;
  }
  if (c->state == GateConnection::State::kIdle) {
    StartNextRequest(c, now);
    if (c->received.empty()) return;
  }
  if (MaybeDispatch(c, now)) return;
  // Still receiving: within the header deadline (or the body's rate) and with no pause over the read timeout.
  Unlist(c);
  SetReceiving(c, std::min(c->head_complete ? BodyDeadline(c) : c->head_started + Ms(options_.header_timeout_ms),
                           now + Ms(options_.read_timeout_ms)));
}

GateClock::time_point ConnectionGate::BodyDeadline(const GateConnection* c) const {
  std::size_t body = c->received.size() - c->head_bytes;
  auto by_rate = c->head_done + Ms(options_.read_timeout_ms) +
                 std::chrono::milliseconds(static_cast<std::int64_t>(body) * 1000 / options_.min_body_rate);
  return std::min(by_rate, c->head_started + Ms(options_.request_timeout_ms));
}

bool ConnectionGate::MaybeDispatch(GateConnection* c, GateClock::time_point now) {
  if (!RequestArrived(c, options_, now)) return false;
  Unlist(c);
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, c->fd, nullptr);
  c->state = GateConnection::State::kBusy;
  dispatch_(c);
  return true;
}

void ConnectionGate::TakeReturned(GateClock::time_point now) {
  std::vector<std::pair<GateConnection*, bool>> returned;
  {
    std::lock_guard<std::mutex> lock(mu_);
    returned.swap(returned_);
  }
  for (auto [c, keep_alive] : returned) {
    if (keep_alive) {
      Watch(c, now);
    } else {
      Close(c, nullptr);
    }
  }
}

void ConnectionGate::Watch(GateConnection* c, GateClock::time_point now) {
  epoll_event ev{};
  ev.events = EPOLLIN | EPOLLRDHUP;
  ev.data.fd = c->fd;
  if (::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c->fd, &ev) != 0) {
    Close(c, nullptr);
    return;
  }
  if (c->received.empty()) {
    SetIdle(c, now);
    return;
  }
  // The next request has begun (pipelined, or while the worker waited for it): its deadlines run on.
  SetReceiving(c, c->head_complete ? BodyDeadline(c) : c->head_started + Ms(options_.header_timeout_ms));
  MaybeDispatch(c, now);
}

void ConnectionGate::SetIdle(GateConnection* c, GateClock::time_point now) {
  c->state = GateConnection::State::kIdle;
  c->deadline = now + Ms(options_.idle_timeout_ms);
  timers_.emplace(c->deadline, c);
  c->idle_pos = idle_.insert(idle_.end(), c);
  std::list<GateConnection*>& by_address = addresses_[c->address].idle;
  c->address_idle_pos = by_address.insert(by_address.end(), c);
}

void ConnectionGate::SetReceiving(GateConnection* c, GateClock::time_point deadline) {
  c->state = GateConnection::State::kReceiving;
  c->deadline = deadline;
  timers_.emplace(deadline, c);
}

void ConnectionGate::Unlist(GateConnection* c) {
  if (c->state == GateConnection::State::kBusy) return;
  if (c->state == GateConnection::State::kIdle) {
    idle_.erase(c->idle_pos);
    addresses_[c->address].idle.erase(c->address_idle_pos);
  }
  timers_.erase({c->deadline, c});
}

void ConnectionGate::Close(GateConnection* c, const ConnectionEvent* event) {
  Unlist(c);
  ::close(c->fd);  // also leaves the epoll set
  if (auto it = addresses_.find(c->address); it != addresses_.end() && --it->second.open <= 0) addresses_.erase(it);
  if (event) metrics_->RecordConnection(*event);
  connections_.erase(c->fd);
  metrics_->SetOpenConnections(static_cast<std::int64_t>(connections_.size()));
}

void ConnectionGate::Expire(GateClock::time_point now) {
  while (!timers_.empty() && timers_.begin()->first <= now) {
    GateConnection* c = timers_.begin()->second;
    if (c->state == GateConnection::State::kIdle) {
      ConnectionEvent idle = ConnectionEvent::kIdleTimeout;
      Close(c, &idle);
      continue;
    }
    // Receiving, too slowly: say why (408), then close.
    std::string reply = RawProblemResponse(RequestTimeoutProblem(options_));
    [[maybe_unused]] ssize_t sent = ::send(c->fd, reply.data(), reply.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    ::shutdown(c->fd, SHUT_WR);
    ConnectionEvent cut = c->head_complete ? ConnectionEvent::kBodyTimeout : ConnectionEvent::kHeaderTimeout;
    Close(c, &cut);
  }
}

int ConnectionGate::WaitMs(GateClock::time_point now) const {
  if (timers_.empty()) return kMaxWaitMs;
  auto left = std::chrono::duration_cast<std::chrono::milliseconds>(timers_.begin()->first - now).count() + 1;
  return static_cast<int>(std::clamp<long long>(left, 0, kMaxWaitMs));
}

void ConnectionGate::Shutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_ = true;
  for (auto& [c, keep_alive] : returned_) c->state = GateConnection::State::kIdle;  // back here: closed below
  returned_.clear();
  for (auto& [fd, c] : connections_) {
    if (c->state == GateConnection::State::kBusy) {
      c.release();  // its worker's Return() closes and deletes it
    } else {
      ::close(fd);
    }
  }
  connections_.clear();
  addresses_.clear();
  idle_.clear();
  timers_.clear();
  metrics_->SetOpenConnections(0);
}

}  // namespace fieldtune
