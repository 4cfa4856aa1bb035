#pragma once
// The control socket's server: RUNTIME_DIR/control.sock (AF_UNIX stream, mode
// 0660, so only the service's user and group may talk to it) and beside it
// admin.sock (mode 0600: only the daemon's user, and root); the client is
// service/control/control_client.h. The two serve the same verbs; each has
// its own backlog and accept budget, so a member of the group who connects
// faster than control.sock accepts cannot keep `systemctl reload` or root's
// `lippmann ctl status` waiting (issue 26). One request line per
// connection (control_protocol.h: "status", "next-scene", "recalibrate",
// "screenshot"), one JSON line back, for "screenshot" followed by png_bytes of
// PNG data; then the daemon closes the connection.
//
// Served from the event loop without ever blocking it: every socket is
// non-blocking, each connection has its own buffers and one deadline for the
// whole request and another for the whole reply, and the number of
// connections is capped. A client that trickles its request, never sends it,
// or reads a screenshot slowly costs the loop a few system calls per wake-up,
// and is dropped at its deadline.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/unique_fd.h"
#include "service/control/control_protocol.h"

namespace lippmann::daemon {

struct ControlLimits {
  std::size_t max_clients = 16;  ///< more at once are answered "busy" and closed
  std::size_t max_request_bytes = kMaxRequestBytes;
  double request_timeout_s = 1.0;  ///< from accept to the request's newline
  double reply_timeout_s = 10.0;   ///< from the request to the reply's last byte taken
  /// Connections accepted per second, on average, and in a burst: a storm of
  /// clients waits in the kernel's backlog instead of taking the loop's time
  /// (a status reply costs the loop about 0.1-0.2 ms; 64 a second, about 1 %).
  double max_accepts_per_s = 64;
  double accept_burst = 32;
  /// Per peer (SO_PEERCRED): no process holds more than max_per_peer
  /// connections, nor does any uid other than root and the daemon's own; and
  /// those other uids together leave reserved_slots of max_clients free, so
  /// that `systemctl reload` (root) and the daemon's user always get in
  /// while a member of the socket's group holds all it may.
  std::size_t max_per_peer = 4;
  std::size_t reserved_slots = 2;
};

/// A connected peer as the kernel tells it (SO_PEERCRED).
struct PeerCredentials {
  int pid = 0;
  unsigned uid = 0;
};

/// Why a new connection from `peer` gets no slot (empty: it does), given
/// the peers holding the open connections; `privileged`: root or the
/// daemon's own uid. The policy of ControlLimits' per-peer limits, pure.
std::string slot_refusal(const PeerCredentials& peer, bool privileged, const std::vector<PeerCredentials>& open,
                         const std::vector<bool>& open_privileged, const ControlLimits& limits);

/// What the server has seen since it started (for status).
struct ControlCounters {
  std::uint64_t served = 0;        ///< requests answered in full
  std::uint64_t refused_busy = 0;  ///< connections over max_clients, or over a peer's share
  std::uint64_t bad_requests = 0;  ///< too long, not ASCII, empty
  std::uint64_t timed_out = 0;     ///< dropped at a deadline
  std::uint64_t disconnected = 0;  ///< went away before the reply was taken
  std::uint64_t throttled = 0;     ///< times accepting paused for the rate limit
};

class ControlServer {
 public:
  using Handler = std::function<ControlReply(const ControlRequest& request)>;

  /// Binds `socket_path` (a stale socket file is replaced), mode 0660, and,
  /// when `admin_path` is not empty, `admin_path` mode 0600, whose peers
  /// must be root or the daemon's own uid. Throws std::runtime_error naming
  /// the path when control.sock cannot be bound; an admin socket that cannot
  /// be is left out, and admin_error() says why.
  ControlServer(std::filesystem::path socket_path, Handler handler, ControlLimits limits = {},
                std::filesystem::path admin_path = {});
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// One descriptor for the event loop (an epoll set of the listening socket,
  /// the connections and the deadline timer): readable when serve_ready has work.
  int poll_fd() const { return epoll_.get(); }
  const std::filesystem::path& path() const { return listeners_[0].path; }
  /// Empty when there is none.
  std::filesystem::path admin_path() const {
    return listeners_.size() > 1 ? listeners_[1].path : std::filesystem::path{};
  }
  /// Why the admin socket asked for could not be bound (empty when it was).
  const std::string& admin_error() const { return admin_error_; }

  /// Does what is ready (accepts, reads, answers, writes, drops what is past
  /// its deadline) and returns; never waits.
  void serve_ready();

  std::size_t connections() const { return clients_.size(); }
  const ControlCounters& counters() const { return counters_; }

 private:
  /// A listening socket with its own accept budget (a token bucket).
  struct Listener {
    std::filesystem::path path;
    common::UniqueFd fd;
    bool admin = false;
    double tokens = 0;
    std::int64_t tokens_ns = 0;
    bool accepting = true;  ///< in the epoll set
  };
  struct Client {
    common::UniqueFd fd;
    PeerCredentials peer;
    bool privileged = false;
    RequestReader reader;
    std::string out;  ///< reply line and payload
    std::size_t sent = 0;
    std::int64_t deadline_ns = 0;
    bool replying = false;
  };
  void listen_on(std::filesystem::path path, bool admin);
  void accept_all(Listener& l, std::int64_t now);
  /// False when the client is finished (answered, gone or refused).
  bool on_readable(Client& c, std::int64_t now);
  bool on_writable(Client& c);
  void answer(Client& c, std::int64_t now);
  void drop_expired(std::int64_t now);
  void arm_deadline_timer();
  /// Refills the listener's accept budget; true when a connection may be accepted.
  bool may_accept(Listener& l, std::int64_t now) const;
  void set_accepting(Listener& l, bool on);

  Handler handler_;
  ControlLimits limits_;
  common::UniqueFd epoll_, timer_;
  std::vector<Listener> listeners_;  ///< control.sock, then admin.sock when there is one
  std::map<int, Client> clients_;    ///< by descriptor
  ControlCounters counters_;
  std::string admin_error_;
};

}  // namespace lippmann::daemon
