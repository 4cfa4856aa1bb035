#include "service/daemon/slot_report.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace lippmann::daemon {
namespace {

using nlohmann::json;

std::string str_or(const json& j, const char* key, const std::string& fallback = "unknown") {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  return it != j.end() && it->is_string() && !it->get<std::string>().empty() ? it->get<std::string>() : fallback;
}

// RAUC's slot entries: "slots": [{"rootfs.0": {"bootname": "A", "boot_status": ..., "slot_status": {...}}}, ...].
json rauc_slot(const json& rauc, const std::string& bootname) {
  if (!rauc.is_object() || !rauc.contains("slots") || !rauc["slots"].is_array()) return nullptr;
  for (const json& entry : rauc["slots"]) {
    if (!entry.is_object()) continue;
    for (const auto& [name, slot] : entry.items())
      if (slot.is_object() && str_or(slot, "bootname", "") == bootname) return slot;
  }
  return nullptr;
}

std::string slot_version(const json& slot) {
  if (!slot.is_object()) return "unknown";
  const auto st = slot.find("slot_status");
  if (st == slot.end() || !st->is_object()) return "unknown";
  const auto b = st->find("bundle");
  return b != st->end() ? str_or(*b, "version") : "unknown";
}

// GRUB would boot `s` (packaging/grub-ab.cfg): OK=1 and fewer than 3 tries.
bool bootable(const json& env, const std::string& s) {
  const std::string ok = str_or(env, (s + "_OK").c_str(), "");
  const std::string tries = str_or(env, (s + "_TRY").c_str(), "0");
  return ok == "1" && (tries == "0" || tries == "1" || tries == "2");
}

}  // namespace

json slot_report(const std::string& text, const std::string& path) {
  const json raw = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (raw.is_discarded() || !raw.is_object()) return {{"error", path + ": not the JSON object lippmann-slot writes"}};
  const std::string booted = str_or(raw, "booted", "");
  if (booted.empty()) return {{"error", path + ": no booted slot (the kernel command line had no rauc.slot=)"}};
  const json rauc = raw.value("rauc", json(nullptr));
  const json env = raw.value("grubenv", json::object());
  const json mine = rauc_slot(rauc, booted);

  // Over ORDER: the other slot (the last one not booted) and the next boot
  // (the first one GRUB would boot).
  std::string other, next_boot;
  std::istringstream order(str_or(env, "ORDER", ""));
  for (std::string s; order >> s;) {
    if (s != booted) other = s;
    if (next_boot.empty() && bootable(env, s)) next_boot = s;
  }

  json r = {
      {"booted", booted},
      {"version", slot_version(mine)},
      {"boot_status", str_or(mine, "boot_status")},
      {"next_boot", next_boot.empty() ? json("none (GRUB falls back to the first slot marked good)") : json(next_boot)},
      {"reported", str_or(raw, "reported")},
      {"last_failure", nullptr},
      {"failures", 0}};
  if (!other.empty()) {
    const json theirs = rauc_slot(rauc, other);
    r["other"] = {{"slot", other},
                  {"version", slot_version(theirs)},
                  {"boot_status", str_or(theirs, "boot_status")},
                  {"bootable", bootable(env, other)}};
  } else {
    r["other"] = nullptr;
  }
  if (const auto f = raw.find("failures"); f != raw.end() && f->is_array() && !f->empty()) {
    r["failures"] = f->size();
    if (f->back().is_string()) r["last_failure"] = f->back();
  }
  if (rauc.is_null()) r["rauc_error"] = "rauc status gave nothing (is rauc.service running?)";
  return r;
}

json read_slot_report(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return nullptr;
  std::ifstream in(path, std::ios::binary);
  if (!in) return {{"error", path + ": cannot be read"}};
  std::ostringstream s;
  s << in.rdbuf();
  return slot_report(s.str(), path);
}

}  // namespace lippmann::daemon
