#pragma once
// The root slots as `lippmann ctl status` shows them ("slots"): what the
// board image's lippmann-slot script wrote (packaging/slots/lippmann-slot:
// the booted slot from the kernel command line, RAUC's `rauc status
// --detailed` JSON, GRUB's variables, the last failed tries), read by the
// daemon, which may not read /proc/cmdline or the EFI partition itself.
// Pure: the file's text in, the report out (docs/image.md, "Updates").

#include <nlohmann/json.hpp>
#include <string>

namespace lippmann::daemon {

/// The report of the slots from the text of lippmann-slot's status.json:
/// {"booted": "A", "version": "0.1.0", "boot_status": "good",
///  "other": {"slot": "B", "version": "0.1.0+1", "boot_status": "bad", "bootable": false},
///  "next_boot": "A", "last_failure": "... slot B ... try 3 of 3: ...", "reported": "..."}.
/// A field RAUC did not give is "unknown"; text that is not such a report
/// gives {"error": "<what>"} naming `path`, never a throw.
nlohmann::json slot_report(const std::string& text, const std::string& path);

/// The same from the file at `path`: null where there is none (an image
/// without slots, a PC), {"error": ...} where it cannot be read.
nlohmann::json read_slot_report(const std::string& path);

}  // namespace lippmann::daemon
