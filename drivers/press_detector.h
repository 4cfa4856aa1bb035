#pragma once
// Turns the raw edges of one push button into debounced short and long
// presses. Pure logic over timestamps: the GPIO driver feeds it kernel edge
// events and asks it again at the deadline it names.

#include <cstdint>
#include <optional>

namespace lippmann::drivers {

enum class PressKind { Short, Long };

struct Press {
  PressKind kind = PressKind::Short;
  std::int64_t pressed_ns = 0;   ///< when the (debounced) press began
  std::int64_t duration_ns = 0;  ///< held this long (for Long: at least long_press_ns)
};

class PressDetector {
 public:
  /// A level counts once it has held for `debounce_ns`; a press held for
  /// `long_press_ns` is Long (reported as soon as that time is reached, so the
  /// user sees the effect while still holding), shorter ones are Short
  /// (reported on release).
  PressDetector(std::int64_t debounce_ns, std::int64_t long_press_ns, bool initially_pressed = false);

  /// A raw edge: the button's level (already active-low corrected) is now
  /// `pressed` since `t_ns`. Edges must come in time order. Returns what the
  /// previous level settled into by `t_ns` (same as poll(t_ns) first).
  std::optional<Press> on_edge(bool pressed, std::int64_t t_ns);

  /// What became certain by `now_ns`, if anything. Call after edges and at
  /// next_deadline_ns().
  std::optional<Press> poll(std::int64_t now_ns);

  /// When poll() may next have something to say, if anything is pending.
  std::optional<std::int64_t> next_deadline_ns() const;

  bool pressed() const { return stable_pressed_; }

 private:
  std::int64_t debounce_ns_, long_press_ns_;
  bool raw_pressed_, stable_pressed_;
  std::int64_t raw_since_ns_ = 0;
  std::int64_t press_start_ns_ = 0;
  bool long_reported_ = false;
};

}  // namespace lippmann::drivers
