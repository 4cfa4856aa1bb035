#include "service/daemon/command_router.h"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "service/daemon/status_json.h"

namespace lippmann::daemon {

namespace {

constexpr std::array kVerbs{
    VerbInfo{"status", "", "the status document (its keys: docs/daemon.md, \"Control socket and buttons\")", false},
    VerbInfo{"reload", "[since N]",
             "reload the configuration as SIGHUP does, through the same coalescer (at most one a second), answered "
             "when done (`lippmannd --reload`, the unit's ExecReload); refused with the reason when the "
             "configuration is. Within a second of a reload: a retry reply naming `reload since N`, answered by the "
             "next reload",
             false},
    VerbInfo{"next-scene", "",
             "load the next scene (as a short press of the next-scene button); at most two a second (a retry reply)",
             false},
    VerbInfo{"recalibrate", "", "start a calibration (as the recalibrate button); at most one a second", false},
    VerbInfo{"align", "[on|off|save|reset|QUANTITY +V|-V|=V]",
             "align mode: the pattern, adjustments, the registration file (docs/daemon.md, \"Alignment\"); none: "
             "toggle (as a long press of next-scene)",
             false},
    VerbInfo{"screenshot", "", "what the panel shows, as PNG bytes after the JSON line", false},
    VerbInfo{"test-camera-loss", "", "the cameras fail as a pulled USB cable makes them (the soak)", true},
    VerbInfo{"test-button", "NAME short|long", "a press as the GPIO driver reports it; NAME next_scene or recalibrate",
             true},
    VerbInfo{"test-stall", "MS", "the loop sleeps MS ms (0..60000) after this batch: no frames, no watchdog kicks",
             true},
};

std::string verb_list(bool with_test) {
  std::string s;
  for (const VerbInfo& v : kVerbs) {
    if (v.test_only && !with_test) continue;
    if (!s.empty()) s += ", ";
    s += v.name;
  }
  return s;
}

}  // namespace

std::span<const VerbInfo> control_verbs() {
  return kVerbs;
}

std::string control_verbs_markdown() {
  // A "|" inside a cell would end it, in code spans too.
  auto cell = [](std::string_view text) {
    std::string out;
    for (const char c : text) {
      if (c == '|') out.push_back('\\');
      out.push_back(c);
    }
    return out;
  };
  std::string s = "| verb | argument | what it does |\n| --- | --- | --- |\n";
  for (const VerbInfo& v : kVerbs) {
    s += "| `";
    s += v.name;
    s += "` | ";
    if (*v.argument) s.append("`").append(cell(v.argument)).append("`");
    s += " | ";
    if (v.test_only) s += "**test hook** (`test.hooks`): ";
    s.append(v.help).append(" |\n");
  }
  return s;
}

ControlReply ok_reply(bool ok, const std::string& text) {
  return {json_text(nlohmann::json{{"ok", ok}, {ok ? "message" : "error", text}}), {}};
}

void CommandRouter::bind(const std::string& verb, Handler handler) {
  if (std::none_of(kVerbs.begin(), kVerbs.end(), [&](const VerbInfo& v) { return verb == v.name; }))
    throw std::logic_error("control verb \"" + verb + "\" is not in control_verbs()");
  handlers_[verb] = std::move(handler);
}

std::vector<std::string> CommandRouter::unbound() const {
  std::vector<std::string> out;
  for (const VerbInfo& v : kVerbs)
    if (!handlers_.contains(v.name)) out.emplace_back(v.name);
  return out;
}

ControlReply CommandRouter::route(const ControlRequest& request) const {
  const auto* const info =
      std::find_if(kVerbs.begin(), kVerbs.end(), [&](const VerbInfo& v) { return request.verb == v.name; });
  const auto h = handlers_.find(request.verb);
  if (info == kVerbs.end() || h == handlers_.end() || (info->test_only && !test_verbs_))
    return ok_reply(false, "unknown request \"" + request.verb + "\" (" + verb_list(test_verbs_) + ")");
  return h->second(request.arg);
}

}  // namespace lippmann::daemon
