#pragma once
// The control socket's verbs as a table (after systemd's bus vtables): each
// verb's name, argument, one line of help and whether it is a test hook,
// declared once in control_verbs(); the router binds a handler to each name
// and answers requests by the table. The help in an unknown verb's reply and
// docs/daemon.md's verb list (`lippmannd --control-verbs-markdown`, checked
// by a test) come from the same table.

#include <functional>
#include <map>
#include <span>
#include <string>
#include <utility>

#include "service/control/control_protocol.h"
#include "service/daemon/control_socket.h"

namespace lippmann::daemon {

struct VerbInfo {
  const char* name;
  const char* argument;  ///< "" when it takes none
  const char* help;
  bool test_only;  ///< answered only with the test hooks on (test.hooks)
};

/// Every verb the daemon answers, in the order help lists them.
std::span<const VerbInfo> control_verbs();

/// The verb table as docs/daemon.md shows it (a markdown table).
std::string control_verbs_markdown();

/// {"ok": ok, "message"|"error": text} as one JSON line.
ControlReply ok_reply(bool ok, const std::string& text);

class CommandRouter {
 public:
  using Handler = std::function<ControlReply(const std::string& arg)>;

  /// Binds `verb` (a name in control_verbs(); std::logic_error otherwise).
  void bind(const std::string& verb, Handler handler);
  /// Test-only verbs are answered (else they are unknown).
  void enable_test_verbs(bool on) { test_verbs_ = on; }
  /// Names of control_verbs() with no handler bound (a wiring mistake).
  std::vector<std::string> unbound() const;

  /// Answers one request: its verb's handler, or an error naming the verbs
  /// there are.
  ControlReply route(const ControlRequest& request) const;

 private:
  std::map<std::string, Handler, std::less<>> handlers_;
  bool test_verbs_ = false;
};

}  // namespace lippmann::daemon
