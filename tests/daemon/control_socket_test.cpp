// The control socket's protocol and server in-process (issue 15): a client
// that trickles its request, never sends one, sends too much, or reads its
// reply slowly never holds serve_ready(), and every reply is valid JSON.

#include "service/daemon/control_socket.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/unique_fd.h"
#include "service/control/control_client.h"
#include "service/control/control_protocol.h"
#include "service/control/socket_address.h"

namespace lippmann::daemon {
namespace {

namespace fs = std::filesystem;
using common::UniqueFd;
using State = RequestReader::State;

// ------------------------------------------------------------ the protocol

TEST(RequestReader, GathersALineFromPieces) {
  RequestReader r;
  EXPECT_EQ(r.feed("sta"), State::need_more);
  EXPECT_EQ(r.feed("tu"), State::need_more);
  EXPECT_EQ(r.feed("s\r\nignored"), State::complete);
  EXPECT_EQ(r.line(), "status");
  EXPECT_EQ(r.feed("more\n"), State::complete);  // final
  EXPECT_EQ(r.line(), "status");
}

TEST(RequestReader, TheLimitCountsTheNewline) {
  RequestReader exact(8);
  EXPECT_EQ(exact.feed("1234567\n"), State::complete);
  EXPECT_EQ(exact.line(), "1234567");
  RequestReader over(8);
  EXPECT_EQ(over.feed("1234"), State::need_more);
  EXPECT_EQ(over.feed("5678\n"), State::too_long);
  EXPECT_EQ(over.feed("\n"), State::too_long);
}

TEST(RequestReader, EndOfInputEndsTheLine) {
  RequestReader r;
  r.feed("status");
  EXPECT_EQ(r.end_of_input(), State::complete);
  EXPECT_EQ(r.line(), "status");
  RequestReader nothing;
  EXPECT_EQ(nothing.end_of_input(), State::need_more);
}

TEST(ParseRequest, SplitsVerbAndArgument) {
  std::string error;
  const auto r = parse_request("test-stall 200", error);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->verb, "test-stall");
  EXPECT_EQ(r->arg, "200");
  const auto s = parse_request("status", error);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->arg, "");
}

TEST(ParseRequest, RefusesEmptyAndNonAscii) {
  std::string error;
  EXPECT_FALSE(parse_request("", error));
  EXPECT_EQ(error, "empty request");
  EXPECT_FALSE(parse_request("next-scene caf\xe9", error));
  EXPECT_NE(error.find("byte 14 is 0xe9"), std::string::npos) << error;
  EXPECT_FALSE(parse_request(std::string("sta\0tus", 7), error));
  EXPECT_NE(error.find("0x00"), std::string::npos) << error;
}

TEST(ParseAlign, ModesAndActions) {
  using A = AlignRequest::Action;
  std::string error;
  for (const auto& [arg, action] : std::vector<std::pair<std::string, A>>{{"", A::toggle},
                                                                          {"  ", A::toggle},
                                                                          {"on", A::on},
                                                                          {"off", A::off},
                                                                          {"save", A::save},
                                                                          {" reset ", A::reset}}) {
    const auto r = parse_align(arg, error);
    ASSERT_TRUE(r) << "'" << arg << "': " << error;
    EXPECT_EQ(r->action, action) << arg;
  }
}

TEST(ParseAlign, RelativeAndAbsoluteAdjustments) {
  using Q = AlignRequest::Quantity;
  std::string error;
  struct Case {
    std::string arg;
    Q q;
    bool absolute;
    double value;
  };
  for (const Case& c : std::vector<Case>{{"rotation +0.02", Q::rotation, false, 0.02},
                                         {"rotation -0.02", Q::rotation, false, -0.02},
                                         {"rotation = 0.1", Q::rotation, true, 0.1},
                                         {"rotation =-0.1", Q::rotation, true, -0.1},
                                         {"rotation   =   -1.5e-3", Q::rotation, true, -1.5e-3},
                                         {"pitch-x +0.001", Q::pitch_x, false, 0.001},
                                         {"pitch-y -1E-4", Q::pitch_y, false, -1e-4},
                                         {"pitch +0.001", Q::pitch, false, 0.001},
                                         {"pitch = 6.8", Q::pitch, true, 6.8},
                                         {"offset-x +0.01", Q::offset_x, false, 0.01},
                                         {"offset-y -.5", Q::offset_y, false, -0.5},
                                         {"offset-y = 0", Q::offset_y, true, 0.0}}) {
    const auto r = parse_align(c.arg, error);
    ASSERT_TRUE(r) << c.arg << ": " << error;
    EXPECT_EQ(r->action, AlignRequest::Action::adjust);
    EXPECT_EQ(r->quantity, c.q) << c.arg;
    EXPECT_EQ(r->absolute, c.absolute) << c.arg;
    EXPECT_DOUBLE_EQ(r->value, c.value) << c.arg;
  }
  EXPECT_STREQ(to_string(Q::pitch_x), "pitch-x");
}

TEST(ParseAlign, RefusesWhatIsNotAnAlignRequestSayingWhatIs) {
  std::string error;
  for (const std::string arg : {"sideways",        "rotation",
                                "rotation 0.1",    "rotation +",
                                "rotation =",      "rotation = ",
                                "rotation +nan",   "rotation +inf",
                                "rotation = inf",  "rotation +0x10",
                                "rotation +1e",    "rotation +1.2.3",
                                "rotation +1,5",   "rotation ++1",
                                "rotation = +-1",  "rotation = 1 2",
                                "rotation + 1",    "on off",
                                "save now",        "pitch_x +1",
                                "rotation +1e400", "rotation +000000000000000000000000000000001"}) {
    error.clear();
    EXPECT_FALSE(parse_align(arg, error)) << arg;
    EXPECT_FALSE(error.empty()) << arg;
  }
  EXPECT_FALSE(parse_align("rotation 0.1", error));
  EXPECT_NE(error.find("+0.1"), std::string::npos) << error;
  EXPECT_NE(error.find("= 0.1"), std::string::npos) << error;
  EXPECT_FALSE(parse_align("wobble", error));
  EXPECT_NE(error.find("rotation (deg), pitch-x"), std::string::npos) << error;
}

TEST(ErrorReply, IsValidJsonWhateverTheMessage) {
  const std::string nasty = "quote \" backslash \\ newline \n latin-1 caf\xe9 end";
  const auto j = nlohmann::json::parse(error_reply(nasty));
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_NE(j["error"].get<std::string>().find("quote \" backslash"), std::string::npos);
  EXPECT_EQ(error_reply("x").find('\n'), std::string::npos);
}

// ------------------------------------------------------------ the server

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lippmann_control_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void start(ControlLimits limits, ControlServer::Handler handler = {}, bool admin = false) {
    if (!handler)
      handler = [this](const ControlRequest& r) {
        verbs_.push_back(r.verb);
        return ControlReply{R"({"ok":true,"verb":")" + r.verb + "\"}", r.verb == "screenshot" ? payload_ : ""};
      };
    server_ = std::make_unique<ControlServer>(dir_ / "control.sock", handler, limits,
                                              admin ? dir_ / "admin.sock" : fs::path{});
  }

  UniqueFd connect_client() const {
    UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    const std::string p = server_->path().string();
    std::memcpy(a.sun_path, p.c_str(), p.size() + 1);
    EXPECT_EQ(::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    return fd;
  }
  static void send_text(int fd, const std::string& s) {
    ASSERT_EQ(::send(fd, s.data(), s.size(), MSG_NOSIGNAL), ssize_t(s.size()));
  }
  /// What the client has been sent so far, without waiting.
  static std::string received(int fd) {
    std::string all;
    char buf[65536];
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n <= 0) return all;
      all.append(buf, std::size_t(n));
    }
  }
  /// Serves for `ms` as the daemon's loop would (poll on poll_fd, serve_ready).
  void serve_for(int ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{.fd = server_->poll_fd(), .events = POLLIN, .revents = 0};
      if (::poll(&p, 1, 10) > 0) server_->serve_ready();
    }
  }

  fs::path dir_;
  std::unique_ptr<ControlServer> server_;
  std::vector<std::string> verbs_;
  std::string payload_;
};

TEST_F(ControlServerTest, ATrickledRequestDoesNotHoldTheServer) {
  start({});
  UniqueFd slow = connect_client();
  send_text(slow.get(), "sta");
  server_->serve_ready();  // must return with the request unfinished, not wait for the rest
  serve_for(30);
  EXPECT_TRUE(verbs_.empty());
  EXPECT_EQ(server_->connections(), 1U);
  // Another client is served meanwhile.
  UniqueFd other = connect_client();
  send_text(other.get(), "next-scene\n");
  serve_for(30);
  ASSERT_EQ(verbs_.size(), 1U);
  EXPECT_EQ(verbs_[0], "next-scene");
  // The slow one's request completes later, intact.
  send_text(slow.get(), "tus\n");
  serve_for(30);
  ASSERT_EQ(verbs_.size(), 2U);
  EXPECT_EQ(verbs_[1], "status");
  EXPECT_EQ(nlohmann::json::parse(received(slow.get()))["verb"], "status");
  EXPECT_EQ(server_->counters().served, 2U);
}

TEST_F(ControlServerTest, ARequestHasOneDeadlineHoweverItTrickles) {
  start({.request_timeout_s = 0.3});
  UniqueFd slow = connect_client();
  // One byte every 50 ms: each restarts nothing; the whole request is late.
  for (const char c : std::string("statu")) {
    send_text(slow.get(), std::string(1, c));
    serve_for(50);
  }
  serve_for(150);
  EXPECT_TRUE(verbs_.empty());
  EXPECT_EQ(server_->connections(), 0U);
  EXPECT_EQ(server_->counters().timed_out, 1U);
  const auto reply = nlohmann::json::parse(received(slow.get()));
  EXPECT_NE(reply["error"].get<std::string>().find("deadline"), std::string::npos);
}

TEST_F(ControlServerTest, HalfOpenConnectionsAreCappedAndExpire) {
  start({.max_clients = 8, .request_timeout_s = 0.2, .accept_burst = 100, .max_per_peer = 64});
  std::vector<UniqueFd> idle;
  idle.reserve(40);
  for (int i = 0; i < 40; ++i) idle.push_back(connect_client());
  serve_for(20);
  EXPECT_EQ(server_->connections(), 8U);
  EXPECT_EQ(server_->counters().refused_busy, 32U);
  const auto busy = nlohmann::json::parse(received(idle.back().get()));
  EXPECT_NE(busy["error"].get<std::string>().find("busy"), std::string::npos);
  serve_for(300);
  EXPECT_EQ(server_->connections(), 0U);
  EXPECT_EQ(server_->counters().timed_out, 8U);
  // And the socket serves again.
  UniqueFd fresh = connect_client();
  send_text(fresh.get(), "status\n");
  serve_for(30);
  EXPECT_EQ(verbs_.size(), 1U);
}

TEST_F(ControlServerTest, AStormOfClientsIsServedAtTheAcceptRateAndWaitsInTheBacklog) {
  start({.max_accepts_per_s = 20, .accept_burst = 5, .max_per_peer = 64});
  std::vector<UniqueFd> storm;
  storm.reserve(20);
  for (int i = 0; i < 20; ++i) {
    storm.push_back(connect_client());
    send_text(storm.back().get(), "status\n");
  }
  serve_for(100);
  // The burst, and what 0.1 s refills (2), give or take a slow machine's timing.
  EXPECT_GE(verbs_.size(), 5U);
  EXPECT_LE(verbs_.size(), 9U);
  EXPECT_GE(server_->counters().throttled, 1U);
  serve_for(1500);  // 20 a second: the rest within 0.75 s
  EXPECT_EQ(verbs_.size(), 20U);
  for (const UniqueFd& c : storm) EXPECT_EQ(nlohmann::json::parse(received(c.get()))["verb"], "status");
}

TEST_F(ControlServerTest, ASlowReaderOfALargeReplyDoesNotHoldTheServer) {
  payload_.assign(8 << 20, 'p');  // far more than a socket buffer holds
  start({.reply_timeout_s = 5.0});
  UniqueFd reader = connect_client();
  send_text(reader.get(), "screenshot\n");
  serve_for(30);  // the reply is queued, most of it still in the server's buffer
  EXPECT_EQ(server_->connections(), 1U);
  UniqueFd other = connect_client();
  send_text(other.get(), "status\n");
  serve_for(30);
  EXPECT_EQ(verbs_.size(), 2U);
  EXPECT_FALSE(received(other.get()).empty());
  // The reader takes its reply at last, whole.
  std::string all;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  auto whole = [&] {
    const auto nl = all.find('\n');
    return nl != std::string::npos && all.size() - nl - 1 >= payload_.size();
  };
  while (!whole() && std::chrono::steady_clock::now() < end) {
    all += received(reader.get());
    serve_for(5);
  }
  const auto nl = all.find('\n');
  ASSERT_NE(nl, std::string::npos);
  EXPECT_EQ(all.size() - nl - 1, payload_.size());
  EXPECT_EQ(server_->counters().served, 2U);
}

TEST_F(ControlServerTest, AReaderThatNeverReadsIsDroppedAtTheReplyDeadline) {
  payload_.assign(8 << 20, 'p');
  start({.reply_timeout_s = 0.2});
  UniqueFd reader = connect_client();
  send_text(reader.get(), "screenshot\n");
  serve_for(400);
  EXPECT_EQ(server_->connections(), 0U);
  EXPECT_EQ(server_->counters().timed_out, 1U);
  EXPECT_EQ(server_->counters().served, 0U);
}

TEST_F(ControlServerTest, BadRequestsGetAnErrorNotTheHandler) {
  start({.max_request_bytes = 64});
  UniqueFd long_one = connect_client();
  send_text(long_one.get(), std::string(100, 'x') + "\n");
  UniqueFd latin = connect_client();
  send_text(latin.get(), "next-scene caf\xe9\n");
  serve_for(50);
  EXPECT_TRUE(verbs_.empty());
  EXPECT_EQ(server_->counters().bad_requests, 2U);
  EXPECT_NE(nlohmann::json::parse(received(long_one.get()))["error"].get<std::string>().find("longer than 64"),
            std::string::npos);
  EXPECT_NE(nlohmann::json::parse(received(latin.get()))["error"].get<std::string>().find("0xe9"), std::string::npos);
}

TEST(SlotRefusal, NoPeerHoldsMoreThanItsShareAndRootKeepsTheReservedSlots) {
  const ControlLimits limits{.max_clients = 6, .max_per_peer = 3, .reserved_slots = 2};
  const PeerCredentials a1{.pid = 100, .uid = 1000}, a2{.pid = 101, .uid = 1000}, b{.pid = 200, .uid = 1001};
  const PeerCredentials root1{.pid = 1, .uid = 0}, root2{.pid = 2, .uid = 0};
  // One process, then one user, up to its share.
  EXPECT_EQ(slot_refusal(a1, false, {a1, a1}, {false, false}, limits), "");
  EXPECT_NE(slot_refusal(a1, false, {a1, a1, a1}, {false, false, false}, limits).find("this process holds 3"),
            std::string::npos);
  EXPECT_NE(slot_refusal(a2, false, {a1, a1, a1}, {false, false, false}, limits).find("this user holds 3"),
            std::string::npos);
  // Other users together leave the reserved slots: 4 of 6.
  const std::vector<PeerCredentials> four{a1, a1, a2, b};
  const std::vector<bool> none(4, false);
  EXPECT_NE(slot_refusal(b, false, four, none, limits).find("kept for root and the daemon's user"), std::string::npos);
  EXPECT_EQ(slot_refusal(root1, true, four, none, limits), "");
  // Root is held to the per-process share only, and to the total.
  EXPECT_EQ(slot_refusal(root2, true, {a1, a1, a2, b, root1}, {false, false, false, false, true}, limits), "");
  EXPECT_NE(slot_refusal(root2, true, {a1, a1, a2, b, root1, root1}, std::vector<bool>(6, true), limits)
                .find("6 connections open"),
            std::string::npos);
  EXPECT_NE(slot_refusal(root1, true, {root1, root1, root1}, {true, true, true}, limits).find("this process"),
            std::string::npos);
}

// Issue 26: one member of the socket's group holding every slot left 3 of
// 10 `ctl status` calls working. Here a real other user (a child that
// setuid()s to nobody) holds as many connections as it can; it gets its
// share, and root still gets in. Needs root (to change uid).
TEST_F(ControlServerTest, AnotherUserHoldingSlotsGetsItsShareAndRootStillGetsIn) {
  if (::geteuid() != 0) GTEST_SKIP() << "SKIP: NEEDS root (a child changes to another uid)";
  start({.max_clients = 6, .request_timeout_s = 5.0, .max_per_peer = 3, .reserved_slots = 2});
  ::chmod(server_->path().c_str(), 0666);  // the other user may connect (the daemon's is 0660 with a group)
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Holds 6 connections, never sending; says how many it has, then waits to be killed.
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    std::vector<int> fds;
    for (int i = 0; i < 6; ++i) {
      const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_un a{};
      a.sun_family = AF_UNIX;
      std::memcpy(a.sun_path, server_->path().c_str(), server_->path().string().size() + 1);
      if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) fds.push_back(fd);
    }
    const char n = char('0' + fds.size());
    static_cast<void>(::write(ready[1], &n, 1));
    ::pause();
    ::_exit(0);
  }
  ::close(ready[1]);
  char n = 0;
  ASSERT_EQ(::read(ready[0], &n, 1), 1);
  ::close(ready[0]);
  EXPECT_EQ(n, '6');  // the kernel queued all six
  serve_for(50);
  EXPECT_EQ(server_->connections(), 3U) << "the other user's share";
  EXPECT_EQ(server_->counters().refused_busy, 3U);
  // Root: a request from this process is served although the other user
  // holds what it may.
  UniqueFd mine = connect_client();
  send_text(mine.get(), "status\n");
  serve_for(30);
  EXPECT_EQ(verbs_, std::vector<std::string>{"status"});
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

// Issue 26: a request over the size limit was answered and the connection
// closed with the client's bytes unread, so the client got ECONNRESET and
// printed "no reply: Connection reset by peer". The real client now shows
// the server's reason.
TEST_F(ControlServerTest, ARefusedRequestsReasonReachesTheRealClient) {
  start({.max_request_bytes = 64});
  std::atomic<bool> stop{false};
  std::thread server([&] {
    while (!stop) {
      pollfd p{.fd = server_->poll_fd(), .events = POLLIN, .revents = 0};
      if (::poll(&p, 1, 10) > 0) server_->serve_ready();
    }
  });
  for (const std::size_t size : {100UL, 5000UL, 300000UL}) {
    try {
      control_ask(server_->path(), std::string(size, 'x'), 5.0);
      ADD_FAILURE() << size << ": no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("request longer than 64 bytes"), std::string::npos)
          << size << " bytes: " << e.what();
    }
  }
  stop = true;
  server.join();
}

TEST_F(ControlServerTest, AThrowingHandlerGivesValidJson) {
  start({}, [](const ControlRequest&) -> ControlReply { throw std::runtime_error("broken \"scene\" caf\xe9"); });
  UniqueFd c = connect_client();
  send_text(c.get(), "status\n");
  serve_for(30);
  const auto reply = nlohmann::json::parse(received(c.get()));
  EXPECT_FALSE(reply["ok"].get<bool>());
  EXPECT_NE(reply["error"].get<std::string>().find("broken \"scene\""), std::string::npos);
}

TEST_F(ControlServerTest, TheClientHasOneDeadlineForTheWholeExchange) {
  start({});
  // Nobody serves: the request must fail after its timeout, not hang.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(control_request(server_->path(), "status", 0.2), std::runtime_error);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
}

// Issue 26: a member of the socket's group connecting faster than the
// accept budget (64 a second) kept control.sock's backlog full, and root's
// status waited behind it (1 of 6 seconds got an answer in the soak). Root
// and the daemon's user now have admin.sock, with a backlog and a budget of
// its own. Here a thread floods control.sock with non-blocking connects for
// as long as the test runs; the status through admin.sock is answered
// within its deadline, and control.sock's budget is spent the whole time.
TEST_F(ControlServerTest, AConnectionFloodOnControlSockLeavesTheAdminSocketAnswering) {
  start({.max_accepts_per_s = 20, .accept_burst = 5}, {}, true);
  ASSERT_EQ(server_->admin_path(), admin_socket_beside(server_->path()));
  EXPECT_EQ(preferred_socket(server_->path()), server_->admin_path()) << "root may open it";
  struct stat st {};
  ASSERT_EQ(::stat(server_->admin_path().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  std::atomic<bool> stop{false};
  std::atomic<long> flooded{0};
  std::thread flood([&] {
    const sockaddr_un a = socket_address(server_->path());
    std::vector<UniqueFd> open;
    while (!stop) {
      UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
      if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) {
        static_cast<void>(::send(fd.get(), "status\n", 7, MSG_NOSIGNAL));
        open.push_back(std::move(fd));
        ++flooded;
        if (open.size() > 400) open.erase(open.begin(), open.begin() + 200);
      } else {
        std::this_thread::yield();  // EAGAIN: the backlog is full, as the flooder wants it
      }
    }
  });
  std::thread server([&] {
    while (!stop) {
      pollfd p{.fd = server_->poll_fd(), .events = POLLIN, .revents = 0};
      if (::poll(&p, 1, 10) > 0) server_->serve_ready();
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the backlog is full by now
  std::string answered;
  try {
    answered = control_ask(server_->admin_path(), "status", 2.0).value("verb", "");
  } catch (const std::exception& e) {
    answered = e.what();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  server.join();
  flood.join();
  EXPECT_EQ(answered, "status") << "through admin.sock during the flood";
  EXPECT_GT(flooded.load(), 64) << "the flood filled control.sock's backlog";
  EXPECT_GE(server_->counters().throttled, 3U) << "control.sock's budget was spent again and again";
}

// The admin socket is for root and the daemon's user: its mode says so, and
// a peer of another uid that gets a connection anyway (here: the test makes
// the socket 0666) is refused with the reason. Needs root (to change uid).
TEST_F(ControlServerTest, TheAdminSocketRefusesOtherUsers) {
  if (::geteuid() != 0) GTEST_SKIP() << "SKIP: NEEDS root (a child changes to another uid)";
  start({}, {}, true);
  ::chmod(server_->admin_path().c_str(), 0666);
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(2);
    ::close(out[0]);
    std::string said;
    try {
      said = control_ask(server_->admin_path(), "status", 2.0).dump();
    } catch (const std::exception& e) {
      said = e.what();
    }
    static_cast<void>(::write(out[1], said.data(), said.size()));
    ::_exit(0);
  }
  ::close(out[1]);
  serve_for(300);
  std::string said;
  char buf[512];
  for (ssize_t n = 0; (n = ::read(out[0], buf, sizeof buf)) > 0;) said.append(buf, std::size_t(n));
  ::close(out[0]);
  ::waitpid(child, nullptr, 0);
  EXPECT_NE(said.find("for root and the daemon's user only"), std::string::npos) << said;
  EXPECT_TRUE(verbs_.empty());
}

// An admin socket that cannot be bound (here: a path longer than sun_path)
// leaves control.sock serving alone, with the reason for the caller to log.
TEST(ControlServer, AnAdminSocketThatCannotBeBoundLeavesControlSockServing) {
  const fs::path dir = fs::temp_directory_path() / ("lippmann_control_admin_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path too_long = dir / std::string(200, 'a');
  ControlServer server(
      dir / "control.sock",
      [](const ControlRequest&) {
        return ControlReply{R"({"ok":true})", ""};
      },
      {}, too_long);
  EXPECT_TRUE(server.admin_path().empty());
  EXPECT_NE(server.admin_error().find("too long"), std::string::npos) << server.admin_error();
  EXPECT_TRUE(fs::exists(dir / "control.sock"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lippmann::daemon
