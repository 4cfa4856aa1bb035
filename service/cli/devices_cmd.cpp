// `lippmann devices`: the cameras (V4L2 and libcamera) with their formats, the
// GPIO chips with their lines and the DRM devices with their connectors, so a
// user can write the configuration's device names from what is really there.

#include <iostream>
#include <memory>

#include "common/build_features.h"
#include "drivers/device_inventory.h"
#include "service/cli/commands.h"

namespace lippmann::cli {

namespace {

void print_cameras(const std::vector<drivers::CameraInfo>& cams, const char* what) {
  std::cout << what << ":\n";
  if (cams.empty()) std::cout << "  (none)\n";
  for (const auto& c : cams) {
    std::cout << "  " << (c.id.empty() ? "(libcamera)" : c.id);
    if (!c.card.empty()) std::cout << "  '" << c.card << "'";
    std::cout << "\n";
    for (const auto& s : c.stable_names) std::cout << "    also " << s << "\n";
    if (!c.error.empty()) std::cout << "    error: " << c.error << "\n";
    for (const auto& f : c.formats) {
      std::cout << "    " << f.format << ":";
      for (const auto& s : f.sizes) std::cout << " " << s;
      std::cout << "\n";
    }
  }
}

}  // namespace

void add_devices(CLI::App& app) {
  auto* cmd = app.add_subcommand(kDevicesCommand.name, kDevicesCommand.summary);
  auto no_libcamera = std::make_shared<bool>(false);
  cmd->add_flag("--no-libcamera", *no_libcamera, "Skip libcamera (it probes every media device)");
  cmd->callback([no_libcamera] {
    print_cameras(drivers::list_v4l2_cameras(), "V4L2 cameras");
    if (!*no_libcamera) print_cameras(drivers::list_libcamera_cameras(), "libcamera cameras");

    std::cout << "GPIO chips:\n";
    const auto chips = drivers::list_gpio_chips();
    // A chip list has no place for a note: a build without libgpiod says so here.
    if (chips.empty())
      std::cout << "  (none" << (common::kGpiod.built ? "" : ": " + common::none_built_message(common::kGpiod))
                << ")\n";
    for (const auto& chip : chips) {
      std::cout << "  " << chip.name << "  label '" << chip.label << "', " << chip.lines.size() << " lines\n";
      for (const auto& l : chip.lines) {
        std::cout << "    " << l.offset << " " << (l.name.empty() ? "(unnamed)" : l.name) << " "
                  << (l.output ? "output" : "input") << (l.active_low ? " active-low" : "");
        if (l.used) std::cout << " used by '" << l.consumer << "'";
        std::cout << "\n";
      }
    }

    std::cout << "DRM devices:\n";
    const auto drm = drivers::list_drm_devices();
    if (drm.empty()) std::cout << "  (none)\n";
    for (const auto& d : drm) {
      std::cout << "  " << d.path << "  driver " << (d.driver.empty() ? "?" : d.driver) << "\n";
      if (!d.error.empty()) std::cout << "    error: " << d.error << "\n";
      for (const auto& c : d.connectors) {
        std::cout << "    " << c.name << " " << c.status;
        for (std::size_t i = 0; i < c.modes.size() && i < 6; ++i) std::cout << " " << c.modes[i];
        if (c.modes.size() > 6) std::cout << " (+" << c.modes.size() - 6 << " more)";
        std::cout << "\n";
      }
    }
  });
}

}  // namespace lippmann::cli
