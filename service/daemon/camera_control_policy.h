#pragma once
// When to lock the two cameras' exposure and white balance, at what values,
// and when to let them go again (docs/daemon.md, "Camera controls"). Pure:
// it acts on the cameras only through drivers::CameraControls (the driver's,
// or a fake in the tests) and says what it did as messages for the log; its
// caller (camera_controls.h) feeds it the room's state after every pair.
//
//   open      power_line set (cameras.power_line_hz); exposure and white
//             balance put back in auto (a device keeps what the last
//             process locked): settling
//   settling  both rooms established and settle_s in auto: lock. Each
//             camera's auto values are read and set as manual values;
//             matched between the cameras where they are close (below)
//   locked    a room relearned (a real change: the lights) more than
//             kLockGraceS after the lock: back to auto, settling again;
//             a relearn right after the lock is the lock's own step and
//             keeps it
//
// Matching: the exposure time of both cameras is the geometric mean of
// their auto exposures when those differ by at most kMatchRatio (each
// camera's brightness moves by at most its square root, 22 %); the same
// exposure gives both views the same motion blur and exposure midpoint,
// which pairing and the skew model assume. Further apart (a lamp in one
// view), each keeps its own: a camera made 2x too dark or bright costs more
// than the match gains. Gain stays each camera's own (its unit is the
// model's). White balance: kelvin matched at the mean within
// kMatchKelvin, colour gains within kMatchColourRatio, else each its own.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera_controls.h"

namespace lippmann::daemon {

struct ControlPolicyConfig {
  bool lock = true;       ///< cameras.lock_controls
  int power_line_hz = 0;  ///< cameras.power_line_hz: 50, 60; 0 leaves the camera's setting
  double settle_s = 2;    ///< cameras.settle_s: in auto at least this long before a lock
  /// cameras.auto_white_balance is set: white balance is the user's, left alone.
  bool white_balance_configured = false;
};

/// A camera's room model, after a pair.
struct RoomState {
  bool established = false;
  long relearned = 0;  ///< how often it started learning again after a global change
};

class CameraControlPolicy {
 public:
  static constexpr double kMatchRatio = 1.5;
  static constexpr double kMatchKelvin = 500;
  static constexpr double kMatchColourRatio = 1.15;
  static constexpr double kLockGraceS = 2;

  explicit CameraControlPolicy(ControlPolicyConfig config = {}) : config_(config) {}

  /// The cameras were opened: their controls (null: a camera with none; both
  /// must outlive close()). Returns what was done, for the log.
  std::vector<std::string> open(std::array<drivers::CameraControls*, 2> cameras, std::int64_t now_ns);
  /// The cameras are closing: what was locked is put back in auto (the
  /// device keeps its controls after us), then nothing is touched any more.
  void close();
  /// After each pair, both rooms' state: what was done (usually nothing).
  std::vector<std::string> step(const std::array<RoomState, 2>& rooms, std::int64_t now_ns);

  enum class Phase { closed, off, settling, locked };
  Phase phase() const { return phase_; }
  /// How many locks were taken, and how many of them after a real change.
  int locks() const { return locks_; }
  int relocks() const { return relocks_; }

  /// What one camera's exposure or white balance is doing.
  struct Lock {
    /// "none" (no such controls), "auto", "locked", "auto (lock refused: ...)",
    /// "left alone (cameras.lock_controls = false)", ...
    std::string state = "none";
    /// The manual values set, by control (to_string(Control)), while locked.
    std::vector<std::pair<drivers::Control, double>> values;
  };
  struct CameraState {
    Lock exposure, white_balance;
    std::string power_line = "none";  ///< "50 Hz", "left as the camera has it", "refused: ...", "none"
  };
  const CameraState& camera(int side) const { return state_[side]; }
  /// Whether the last lock matched the cameras' exposure / white balance,
  /// and if not, why not.
  const std::string& exposure_match() const { return exposure_match_; }
  const std::string& white_balance_match() const { return white_balance_match_; }

  /// {"phase", "locks", "relocks", "settle_s", "exposure_match",
  /// "white_balance_match", "left": {...}, "right": {...}}: each camera's
  /// controls (control, native, min, max, default, value) and its locks.
  nlohmann::json report() const;

 private:
  std::vector<std::string> lock(std::int64_t now_ns);
  std::vector<std::string> to_auto(std::int64_t now_ns, const std::string& why);
  void lock_exposure(std::vector<std::string>& log);
  void lock_white_balance(std::vector<std::string>& log);

  ControlPolicyConfig config_;
  std::array<drivers::CameraControls*, 2> cams_{};
  Phase phase_ = Phase::closed;
  std::int64_t since_ns_ = 0;                // settling: in auto since; locked: locked at
  std::array<long, 2> relearned_at_lock_{};  // the rooms' relearned counts the lock saw
  std::array<CameraState, 2> state_{};
  std::string exposure_match_, white_balance_match_;
  int locks_ = 0, relocks_ = 0;
};

std::string to_string(CameraControlPolicy::Phase p);

}  // namespace lippmann::daemon
