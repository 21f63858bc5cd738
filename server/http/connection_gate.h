// The HTTP server's connection front: one thread accepts and watches every open connection with epoll, reads each
// request's line and headers itself (and a small body sent with them), and hands a connection to a worker only when
// that much has arrived; a worker gives a keep-alive connection back after its response. An idle or slow client
// therefore costs a file descriptor, never a worker. The front enforces the header deadline, the keep-alive idle
// timeout, the minimum body rate of the bodies it buffers, and the connection limits per address and in total (the
// oldest idle connection is closed to make room; with none idle a new connection is refused with a 503).
// Thread-safety: Run() on one thread; Stop() and Return() from any thread; Dispatch is called on Run()'s thread.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "server/base/metrics.h"
#include "server/codec/problem.h"

namespace fieldtune {

struct GateOptions {
  int header_timeout_ms = 10000;   // first byte of a request to the end of its headers
  int request_timeout_ms = 60000;  // first byte of a request to the end of a buffered body
  int idle_timeout_ms = 5000;      // a keep-alive or new connection with no request started
  int read_timeout_ms = 5000;      // the allowance before --min-body-rate counts, as on the worker
  int min_body_rate = 500;         // bytes/s, averaged from the end of the headers
  int max_connections = 4096;
  int max_connections_per_address = 256;
  std::size_t max_head_bytes = 16384;          // a longer head is handed over as it is (httplib refuses it)
  std::size_t max_buffered_body_bytes = 65536;  // a Content-Length body up to this arrives before dispatch
};

using GateClock = std::chrono::steady_clock;

// One accepted connection. Between Dispatch and Return only the worker that holds it touches it.
struct GateConnection {
  int fd = -1;
  std::string address;             // the peer's numeric address: the per-address limit's key
  int port = 0;                    // the peer's port
  std::string local_address;       // the numeric address and port the connection was accepted on
  int local_port = 0;
  std::string received;            // bytes read and not yet consumed (the next request's head, maybe its body)
  std::size_t requests = 0;        // requests served on this connection
  GateClock::time_point head_started;  // when the first byte of the request in `received` arrived
  bool head_complete = false;      // `received` holds the whole head (the worker reads only the body, if any)
  std::size_t head_bytes = 0;      // its length, when complete
  GateClock::time_point head_done;  // when it was complete (the body's minimum rate counts from here)

  // The front's bookkeeping (its thread only).
  enum class State { kIdle, kReceiving, kBusy } state = State::kIdle;
  GateClock::time_point deadline;
  std::size_t body_wanted = 0;      // bytes after the head to buffer before dispatch
  std::list<GateConnection*>::iterator idle_pos, address_idle_pos;
};

// Whether the request at the start of c->received has arrived: its head, and a Content-Length body of up to
// options.max_buffered_body_bytes (or a head over max_head_bytes, which httplib refuses). Records the head when it
// is first seen complete (head_complete, head_bytes, head_done = now, body_wanted). A head with neither
// Content-Length nor Transfer-Encoding (other than GET or HEAD) gets "Content-Length: 0" inserted in c->received,
// its body being empty (RFC 9112 section 6.3), so the worker answers at once instead of reading until a timeout.
bool RequestArrived(GateConnection* c, const GateOptions& options, GateClock::time_point now);

// Whether two header field names (or tokens such as "keep-alive") are equal ignoring ASCII case.
bool EqualsIgnoringCase(std::string_view a, std::string_view b);

// After a request: what is left of c->received (empty lines skipped) is the start of the next one, received `now`.
void StartNextRequest(GateConnection* c, GateClock::time_point now);

// The 408 for a request cut by one of the deadlines (the front's, or the worker's while it reads a body).
Problem RequestTimeoutProblem(const GateOptions& options);

class ConnectionGate {
 public:
  // Runs on the front's thread with a connection whose request has arrived; must not block (enqueue it).
  using Dispatch = std::function<void(GateConnection*)>;

  // `listen_fd`: a bound, listening socket (made non-blocking here; not closed here).
  ConnectionGate(int listen_fd, GateOptions options, Metrics* metrics, Dispatch dispatch);
  ~ConnectionGate();
  ConnectionGate(const ConnectionGate&) = delete;
  ConnectionGate& operator=(const ConnectionGate&) = delete;

  // Serves until Stop(); then closes every connection it holds (those on a worker are closed by their Return).
  // Returns false when it could not start or the listening socket failed.
  bool Run();
  void Stop();

  // A worker is done with `c` (its next request's first bytes, if any, in c->received, as StartNextRequest left
  // them): kept, it waits for its next request (or is dispatched again at once when that has arrived); otherwise,
  // or after Stop(), it is closed.
  void Return(GateConnection* c, bool keep_alive);

 private:
  struct AddressSlot {
    int open = 0;
    std::list<GateConnection*> idle;  // oldest first
  };

  void AcceptAll(GateClock::time_point now);
  // Closes an idle connection when a limit is reached; false when the new connection must be refused.
  bool MakeRoom(const std::string& address, GateClock::time_point now, ConnectionEvent* refusal);
  // The oldest connection of `address`'s idle list (or of all, for "") that has sent nothing yet; one whose
  // request has already arrived is read first and leaves the list. nullptr when none is idle.
  GateConnection* OldestIdle(const std::string& address, GateClock::time_point now);
  void Refuse(int fd, ConnectionEvent refusal);
  void OnReadable(GateConnection* c, GateClock::time_point now);
  // Dispatches `c` when its request has arrived; true when dispatched.
  bool MaybeDispatch(GateConnection* c, GateClock::time_point now);
  void Watch(GateConnection* c, GateClock::time_point now);  // back from a worker
  void SetIdle(GateConnection* c, GateClock::time_point now);
  void SetReceiving(GateConnection* c, GateClock::time_point deadline);
  void Unlist(GateConnection* c);  // out of the idle lists and the timers
  void Close(GateConnection* c, const ConnectionEvent* event);  // event: counted when not null
  void Expire(GateClock::time_point now);
  int WaitMs(GateClock::time_point now) const;
  void TakeReturned(GateClock::time_point now);
  void Shutdown();
  void Wake();
  GateClock::time_point BodyDeadline(const GateConnection* c) const;

  const int listen_fd_;
  const GateOptions options_;
  Metrics* const metrics_;
  const Dispatch dispatch_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;
  int spare_fd_ = -1;  // closed to accept (and refuse) a connection when the process is out of descriptors

  // The front's thread only.
  std::unordered_map<int, std::unique_ptr<GateConnection>> connections_;
  std::unordered_map<std::string, AddressSlot> addresses_;
  std::list<GateConnection*> idle_;  // every idle connection, oldest first
  std::set<std::pair<GateClock::time_point, GateConnection*>> timers_;

  std::mutex mu_;
  bool stop_requested_ = false;  // guarded by mu_
  bool stopped_ = false;         // guarded by mu_: Return closes
  std::vector<std::pair<GateConnection*, bool>> returned_;  // guarded by mu_
};

}  // namespace fieldtune
